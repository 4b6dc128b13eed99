/*
 * The per-robot timing loops of bench_robot.h for one generated robot, selected at compile time:
 *   -DBENCH_ROBOT=puma560 -DBENCH_ROBOT_UPPER=PUMA560 -DBENCH_HEADER="puma560.h"
 * Compiled as C99 with the same flags as the generated code and bench_pinocchio.cpp. With
 * -DBENCH_CASADI_W=size (the work vector of the CasADi peer, harness.py), the peer's C
 * NAME_casadi_rnea (its own translation unit, the same flags) is timed in the same loop.
 */
#include "bench_robot.h"

#include BENCH_HEADER

#define BENCH_CAT_(a, b) a##b
#define BENCH_CAT(a, b) BENCH_CAT_(a, b)
#define BENCH_STR_(a) #a
#define BENCH_STR(a) BENCH_STR_(a)

#define NQ BENCH_CAT(BENCH_ROBOT_UPPER, _NQ)
#define NP BENCH_CAT(BENCH_ROBOT_UPPER, _NP)
#define GENERATED(function) BENCH_CAT(BENCH_ROBOT, BENCH_CAT(_, function))
#define LOCAL(function) BENCH_CAT(BENCH_CAT(bench_, BENCH_ROBOT), BENCH_CAT(_, function))

/* passes x n calls of BODY, with i the pool row, v = NQ i its vector offset and o its output slot. */
#define BENCH_ROBOT_LOOP(NAME, BODY)                                                             \
    static double LOCAL(NAME)(const BenchRobotPool *b, long passes, double *out)                 \
    {                                                                                            \
        long r;                                                                                  \
        int i;                                                                                   \
        const double t0 = bench_now();                                                           \
        for (r = 0; r < passes; ++r) {                                                           \
            for (i = 0; i < b->n; ++i) {                                                         \
                const int v = NQ * i;                                                            \
                double *o = out + NQ * NQ * i;                                                   \
                BODY;                                                                            \
            }                                                                                    \
        }                                                                                        \
        return bench_now() - t0;                                                                 \
    }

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

#ifdef BENCH_CASADI_W
/* CasADi's generated entry point (casadi_int is long long int in its C); its inputs q, qd, qdd, p */
#define CASADI(suffix) BENCH_CAT(BENCH_ROBOT, BENCH_CAT(_casadi_rnea, suffix))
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

const BenchRobot BENCH_CAT(bench_robot_, BENCH_ROBOT) = {
    BENCH_STR(BENCH_ROBOT), NQ, NP, LOCAL(inverse_dynamics), LOCAL(mass_matrix),
    LOCAL(eval_inverse_dynamics), LOCAL(eval_mass_matrix), CASADI_LOOP, CASADI_EVAL};
