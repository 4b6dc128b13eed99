/*
 * The per-robot timing loops of bench_robot.h for one generated robot, selected at compile time:
 *   -DBENCH_ROBOT=puma560 -DBENCH_ROBOT_UPPER=PUMA560 -DBENCH_HEADER="puma560.h"
 * Compiled as C99 with the same flags as the generated code and bench_pinocchio.cpp. With
 * -DBENCH_CASADI_W=size (the work vector of the CasADi peer, harness.py), the peer's C
 * NAME_casadi_rnea (its own translation unit, the same flags) is timed in the same loop; with
 * -DBENCH_CASADI_DERIVATIVES_W=size, CasADi's Jacobian of it, NAME_casadi_rnea_derivatives, likewise.
 * With -DBENCH_DERIVATIVES=1 (the generated header declares them), NAME_inverse_dynamics_derivatives
 * and NAME_forward_dynamics_derivatives. With -DBENCH_REGRESSOR=1 (the header declares NAME_regressor
 * and NAME_base_parameters), the base regressor, its output NQ x NB row-major per pool row. With
 * -DBENCH_FORWARD=1 (the header declares NAME_mass_matrix_inverse), NAME_forward_dynamics and
 * NAME_mass_matrix_inverse; with -DBENCH_CASADI_ABA_W=size and -DBENCH_CASADI_ABA_DERIVATIVES_W=size,
 * the CasADi ABA peer NAME_casadi_aba and its Jacobian NAME_casadi_aba_derivatives.
 */
#include "bench_robot.h"

#include BENCH_HEADER

#define BENCH_CAT_(a, b) a##b
#define BENCH_CAT(a, b) BENCH_CAT_(a, b)
#define BENCH_STR_(a) #a
#define BENCH_STR(a) BENCH_STR_(a)

#define NQ BENCH_CAT(BENCH_ROBOT_UPPER, _NQ)
#define NP BENCH_CAT(BENCH_ROBOT_UPPER, _NP)
#define NN (NQ * NQ)
#define GENERATED(function) BENCH_CAT(BENCH_ROBOT, BENCH_CAT(_, function))
#define LOCAL(function) BENCH_CAT(BENCH_CAT(bench_, BENCH_ROBOT), BENCH_CAT(_, function))

/* passes x n calls of BODY, with i the pool row, v = NQ i its vector offset and o its output slot
 * (STRIDE doubles per row). */
#define BENCH_ROBOT_LOOP_STRIDE(NAME, STRIDE, BODY)                                              \
    static double LOCAL(NAME)(const BenchRobotPool *b, long passes, double *out)                 \
    {                                                                                            \
        long r;                                                                                  \
        int i;                                                                                   \
        const double t0 = bench_now();                                                           \
        for (r = 0; r < passes; ++r) {                                                           \
            for (i = 0; i < b->n; ++i) {                                                         \
                const int v = NQ * i;                                                            \
                double *o = out + (STRIDE) * i;                                                  \
                BODY;                                                                            \
            }                                                                                    \
        }                                                                                        \
        return bench_now() - t0;                                                                 \
    }
#define BENCH_ROBOT_LOOP(NAME, BODY) BENCH_ROBOT_LOOP_STRIDE(NAME, NN, BODY)
/* the derivative loops: BENCH_ROBOT_SLOTS nq x nq outputs per row */
#define BENCH_ROBOT_WIDE_LOOP(NAME, BODY) BENCH_ROBOT_LOOP_STRIDE(NAME, BENCH_ROBOT_SLOTS * NN, BODY)

BENCH_ROBOT_LOOP(inverse_dynamics, GENERATED(inverse_dynamics)(b->p, b->q + v, b->qd + v, b->qdd + v, o))
BENCH_ROBOT_LOOP(mass_matrix, GENERATED(mass_matrix)(b->p, b->q + v, o))

static void LOCAL(eval_inverse_dynamics)(const BenchRobotPool *b, int i, double *tau)
{
    GENERATED(inverse_dynamics)(b->p, b->q + NQ * i, b->qd + NQ * i, b->qdd + NQ * i, tau);
}

static void LOCAL(eval_mass_matrix)(const BenchRobotPool *b, int i, double *M)
{
    GENERATED(mass_matrix)(b->p, b->q + NQ * i, M);
}

#if defined(BENCH_DERIVATIVES) && BENCH_DERIVATIVES
BENCH_ROBOT_WIDE_LOOP(inverse_dynamics_derivatives,
                      GENERATED(inverse_dynamics_derivatives)(b->p, b->q + v, b->qd + v, b->qdd + v, o, o + NN))
/* the return code is checked in eval_forward_dynamics_derivatives; the outputs the call writes keep it
 * in the loop */
BENCH_ROBOT_WIDE_LOOP(forward_dynamics_derivatives,
                      (void)GENERATED(forward_dynamics_derivatives)(b->p, b->q + v, b->qd + v, b->tau + v, o, o + NN,
                                                                    o + 2 * NN))

/* dtau/dq, then dtau/dqd (2 nq^2) */
static void LOCAL(eval_inverse_dynamics_derivatives)(const BenchRobotPool *b, int i, double *d)
{
    GENERATED(inverse_dynamics_derivatives)(b->p, b->q + NQ * i, b->qd + NQ * i, b->qdd + NQ * i, d, d + NN);
}

/* dqdd/dq, dqdd/dqd, M^-1 (3 nq^2), then the return code */
static void LOCAL(eval_forward_dynamics_derivatives)(const BenchRobotPool *b, int i, double *d)
{
    d[3 * NN] = (double)GENERATED(forward_dynamics_derivatives)(b->p, b->q + NQ * i, b->qd + NQ * i, b->tau + NQ * i,
                                                                d, d + NN, d + 2 * NN);
}
#define DERIVATIVE_LOOPS LOCAL(inverse_dynamics_derivatives), LOCAL(forward_dynamics_derivatives)
#define DERIVATIVE_EVALS LOCAL(eval_inverse_dynamics_derivatives), LOCAL(eval_forward_dynamics_derivatives)
#else
#define DERIVATIVE_LOOPS 0, 0
#define DERIVATIVE_EVALS 0, 0
#endif

/* CasADi's generated entry points (casadi_int is long long int in its C); their inputs q, qd, qdd, p */
#define CASADI(suffix) BENCH_CAT(BENCH_ROBOT, BENCH_CAT(_casadi_rnea, suffix))

#ifdef BENCH_CASADI_W
int CASADI()(const double **arg, double **res, long long *iw, double *w, int mem);

static double LOCAL(casadi_work)[BENCH_CASADI_W > 0 ? BENCH_CASADI_W : 1];

static void LOCAL(casadi_call)(const BenchRobotPool *b, int i, double *tau)
{
    const double *arg[4];
    double *res[1];
    arg[0] = b->q + NQ * i;
    arg[1] = b->qd + NQ * i;
    arg[2] = b->qdd + NQ * i;
    arg[3] = b->p;
    res[0] = tau;
    CASADI()(arg, res, 0, LOCAL(casadi_work), 0);
}

BENCH_ROBOT_LOOP(casadi_inverse_dynamics, LOCAL(casadi_call)(b, i, o))
#define CASADI_LOOP LOCAL(casadi_inverse_dynamics)
#define CASADI_EVAL LOCAL(casadi_call)
#else
#define CASADI_LOOP 0
#define CASADI_EVAL 0
#endif

#ifdef BENCH_CASADI_DERIVATIVES_W
int CASADI(_derivatives)(const double **arg, double **res, long long *iw, double *w, int mem);

static double LOCAL(casadi_derivatives_work)[BENCH_CASADI_DERIVATIVES_W > 0 ? BENCH_CASADI_DERIVATIVES_W : 1];

/* dtau/dq, then dtau/dqd (2 nq^2, row-major), as eval_inverse_dynamics_derivatives */
static void LOCAL(casadi_derivatives_call)(const BenchRobotPool *b, int i, double *d)
{
    const double *arg[4];
    double *res[2];
    arg[0] = b->q + NQ * i;
    arg[1] = b->qd + NQ * i;
    arg[2] = b->qdd + NQ * i;
    arg[3] = b->p;
    res[0] = d;
    res[1] = d + NN;
    CASADI(_derivatives)(arg, res, 0, LOCAL(casadi_derivatives_work), 0);
}

BENCH_ROBOT_WIDE_LOOP(casadi_inverse_dynamics_derivatives, LOCAL(casadi_derivatives_call)(b, i, o))
#define CASADI_DERIVATIVES_LOOP LOCAL(casadi_inverse_dynamics_derivatives)
#define CASADI_DERIVATIVES_EVAL LOCAL(casadi_derivatives_call)
#else
#define CASADI_DERIVATIVES_LOOP 0
#define CASADI_DERIVATIVES_EVAL 0
#endif

#if defined(BENCH_REGRESSOR) && BENCH_REGRESSOR
#define NB BENCH_CAT(BENCH_ROBOT_UPPER, _NB)
BENCH_ROBOT_LOOP_STRIDE(regressor, NQ * NB, GENERATED(regressor)(b->p, b->q + v, b->qd + v, b->qdd + v, o))

/* Y (NQ x NB, row-major) */
static void LOCAL(eval_regressor)(const BenchRobotPool *b, int i, double *y)
{
    GENERATED(regressor)(b->p, b->q + NQ * i, b->qd + NQ * i, b->qdd + NQ * i, y);
}

/* the NB base parameters of the pool's p (the row is not used) */
static void LOCAL(eval_base_parameters)(const BenchRobotPool *b, int i, double *base)
{
    (void)i;
    GENERATED(base_parameters)(b->p, base);
}
#define REGRESSOR NB, LOCAL(regressor), LOCAL(eval_regressor), LOCAL(eval_base_parameters)
#else
#define REGRESSOR 0, 0, 0, 0
#endif

#if defined(BENCH_FORWARD) && BENCH_FORWARD
/* the return codes are checked in the evals; the outputs the calls write keep them in the loop */
BENCH_ROBOT_LOOP(forward_dynamics, (void)GENERATED(forward_dynamics)(b->p, b->q + v, b->qd + v, b->tau + v, o))
BENCH_ROBOT_LOOP(mass_matrix_inverse, (void)GENERATED(mass_matrix_inverse)(b->p, b->q + v, o))

/* qdd (nq), then the return code */
static void LOCAL(eval_forward_dynamics)(const BenchRobotPool *b, int i, double *qdd)
{
    qdd[NQ] = (double)GENERATED(forward_dynamics)(b->p, b->q + NQ * i, b->qd + NQ * i, b->tau + NQ * i, qdd);
}

/* M^-1 (nq^2), then the return code */
static void LOCAL(eval_mass_matrix_inverse)(const BenchRobotPool *b, int i, double *minv)
{
    minv[NN] = (double)GENERATED(mass_matrix_inverse)(b->p, b->q + NQ * i, minv);
}
#define FORWARD LOCAL(forward_dynamics), LOCAL(mass_matrix_inverse), LOCAL(eval_forward_dynamics), \
    LOCAL(eval_mass_matrix_inverse)
#else
#define FORWARD 0, 0, 0, 0
#endif

#define CASADI_ABA(suffix) BENCH_CAT(BENCH_ROBOT, BENCH_CAT(_casadi_aba, suffix))

#ifdef BENCH_CASADI_ABA_W
int CASADI_ABA()(const double **arg, double **res, long long *iw, double *w, int mem);

static double LOCAL(casadi_aba_work)[BENCH_CASADI_ABA_W > 0 ? BENCH_CASADI_ABA_W : 1];

/* qdd (nq), then 0 */
static void LOCAL(casadi_aba_call)(const BenchRobotPool *b, int i, double *qdd)
{
    const double *arg[4];
    double *res[1];
    arg[0] = b->q + NQ * i;
    arg[1] = b->qd + NQ * i;
    arg[2] = b->tau + NQ * i;
    arg[3] = b->p;
    res[0] = qdd;
    CASADI_ABA()(arg, res, 0, LOCAL(casadi_aba_work), 0);
    qdd[NQ] = 0.0;
}

BENCH_ROBOT_LOOP(casadi_forward_dynamics, LOCAL(casadi_aba_call)(b, i, o))
#define CASADI_ABA_LOOP LOCAL(casadi_forward_dynamics)
#define CASADI_ABA_EVAL LOCAL(casadi_aba_call)
#else
#define CASADI_ABA_LOOP 0
#define CASADI_ABA_EVAL 0
#endif

#ifdef BENCH_CASADI_ABA_DERIVATIVES_W
int CASADI_ABA(_derivatives)(const double **arg, double **res, long long *iw, double *w, int mem);

static double LOCAL(casadi_aba_derivatives_work)[BENCH_CASADI_ABA_DERIVATIVES_W > 0 ? BENCH_CASADI_ABA_DERIVATIVES_W : 1];

/* dqdd/dq, dqdd/dqd, M^-1 (3 nq^2, row-major), then 0: as eval_forward_dynamics_derivatives */
static void LOCAL(casadi_aba_derivatives_call)(const BenchRobotPool *b, int i, double *d)
{
    const double *arg[4];
    double *res[3];
    arg[0] = b->q + NQ * i;
    arg[1] = b->qd + NQ * i;
    arg[2] = b->tau + NQ * i;
    arg[3] = b->p;
    res[0] = d;
    res[1] = d + NN;
    res[2] = d + 2 * NN;
    CASADI_ABA(_derivatives)(arg, res, 0, LOCAL(casadi_aba_derivatives_work), 0);
    d[3 * NN] = 0.0;
}

BENCH_ROBOT_WIDE_LOOP(casadi_forward_dynamics_derivatives, LOCAL(casadi_aba_derivatives_call)(b, i, o))
#define CASADI_ABA_DERIVATIVES_LOOP LOCAL(casadi_forward_dynamics_derivatives)
#define CASADI_ABA_DERIVATIVES_EVAL LOCAL(casadi_aba_derivatives_call)
#else
#define CASADI_ABA_DERIVATIVES_LOOP 0
#define CASADI_ABA_DERIVATIVES_EVAL 0
#endif

const BenchRobot BENCH_CAT(bench_robot_, BENCH_ROBOT) = {
    BENCH_STR(BENCH_ROBOT), NQ, NP, LOCAL(inverse_dynamics), LOCAL(mass_matrix),
    LOCAL(eval_inverse_dynamics), LOCAL(eval_mass_matrix), CASADI_LOOP, CASADI_EVAL,
    DERIVATIVE_LOOPS, DERIVATIVE_EVALS, CASADI_DERIVATIVES_LOOP, CASADI_DERIVATIVES_EVAL, REGRESSOR, FORWARD,
    CASADI_ABA_LOOP, CASADI_ABA_DERIVATIVES_LOOP, CASADI_ABA_EVAL, CASADI_ABA_DERIVATIVES_EVAL};
