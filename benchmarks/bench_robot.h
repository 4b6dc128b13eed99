/*
 * Timing loops over any generated robot's inverse dynamics, mass matrix, derivatives and base
 * regressor, called from bench_pinocchio.cpp in its per-robot mode (`--robot NAME`).
 *
 * bench_robot.c is compiled once per robot in derive/robots/*.toml, with -DBENCH_ROBOT=name
 * -DBENCH_ROBOT_UPPER=NAME -DBENCH_HEADER="name.h" (harness.py), and defines `bench_robot_name`:
 * the robot's sizes and its loops. The generated functions are called directly in the loops (the
 * generated NAME.c is its own translation unit, the outputs are checksummed after timing), exactly
 * as bench_generated.c calls the SCARA's. bench_robots.c (written by harness.py) lists them all in
 * `bench_robots`, ending with a null pointer.
 */
#ifndef BENCH_ROBOT_H
#define BENCH_ROBOT_H

#ifdef __cplusplus
extern "C" {
#endif

/* The input pool of one robot: n rows of q, qd, qdd and tau (nq each, row-major; tau is the joint
 * force of forward dynamics) and its parameter vector p (np entries, the generated code's order). */
typedef struct {
    int n;
    const double *p;
    const double *q, *qd, *qdd, *tau;
} BenchRobotPool;

/* Output slots per pool row, in units of nq * nq: the widest output is forward dynamics
 * derivatives' dqdd/dq, dqdd/dqd and M^-1. The inverse dynamics and mass matrix loops use the first
 * nq * nq slots of a stride of nq * nq (as before the derivatives were added), the derivative
 * loops a stride of BENCH_ROBOT_SLOTS * nq * nq. */
#define BENCH_ROBOT_SLOTS 3

/* passes x pool->n calls, the result of row i into its output slot; returns the elapsed seconds. */
typedef double (*BenchRobotLoop)(const BenchRobotPool *pool, long passes, double *out);
/* The result for pool row i (tau: nq values; M: nq * nq, row-major; inverse dynamics derivatives:
 * dtau/dq then dtau/dqd, row-major; forward dynamics derivatives: dqdd/dq, dqdd/dqd, M^-1, then the
 * return code as a double). */
typedef void (*BenchRobotEval)(const BenchRobotPool *pool, int i, double *out);

typedef struct {
    const char *name; /* the prefix of the generated functions */
    int nq, np;       /* <PREFIX>_NQ, <PREFIX>_NP */
    BenchRobotLoop inverse_dynamics, mass_matrix;
    BenchRobotEval eval_inverse_dynamics, eval_mass_matrix;
    /* The CasADi peer's C (benchmarks/casadi_peer.py, NAME_casadi_rnea(q, qd, qdd, p)), the same
     * inputs and output as NAME_inverse_dynamics; null pointers when it was not built. */
    BenchRobotLoop casadi_inverse_dynamics;
    BenchRobotEval eval_casadi_inverse_dynamics;
    /* NAME_inverse_dynamics_derivatives and NAME_forward_dynamics_derivatives; null pointers when
     * the generated header does not declare them (harness.py: -DBENCH_DERIVATIVES=1 when it does). */
    BenchRobotLoop inverse_dynamics_derivatives, forward_dynamics_derivatives;
    BenchRobotEval eval_inverse_dynamics_derivatives, eval_forward_dynamics_derivatives;
    /* CasADi's Jacobian of its peer in q and qd (NAME_casadi_rnea_derivatives(q, qd, qdd, p) ->
     * dtau/dq, dtau/dqd, row-major), the same layout as NAME_inverse_dynamics_derivatives; null
     * pointers when it was not built. */
    BenchRobotLoop casadi_inverse_dynamics_derivatives;
    BenchRobotEval eval_casadi_inverse_dynamics_derivatives;
    /* NAME_regressor (the base regressor Y, nq x nb row-major, its loop a stride of nq * nb doubles
     * per row) and NAME_base_parameters (nb values from the pool's p, whatever the row); nb = 0 and
     * null pointers when the generated header does not declare them (harness.py:
     * -DBENCH_REGRESSOR=1 when it does). */
    int nb; /* <PREFIX>_NB */
    BenchRobotLoop regressor;
    BenchRobotEval eval_regressor, eval_base_parameters;
    /* NAME_forward_dynamics (qdd, nq values) and NAME_mass_matrix_inverse (M^-1, nq * nq row-major),
     * each result followed by the return code as a double; null pointers when the generated header
     * does not declare NAME_mass_matrix_inverse (harness.py: -DBENCH_FORWARD=1 when it does). */
    BenchRobotLoop forward_dynamics, mass_matrix_inverse;
    BenchRobotEval eval_forward_dynamics, eval_mass_matrix_inverse;
    /* The CasADi ABA peer (benchmarks/casadi_peer.py, NAME_casadi_aba(q, qd, tau, p) -> qdd) and
     * CasADi's Jacobian of it in q, qd and tau (NAME_casadi_aba_derivatives -> dqdd/dq, dqdd/dqd,
     * M^-1, row-major), each result followed by 0 (a return code); null pointers when not built. */
    BenchRobotLoop casadi_forward_dynamics, casadi_forward_dynamics_derivatives;
    BenchRobotEval eval_casadi_forward_dynamics, eval_casadi_forward_dynamics_derivatives;
} BenchRobot;

/* Monotonic wall clock in seconds (bench_generated.c). */
double bench_now(void);

/* Every robot built in, then a null pointer (bench_robots.c). */
extern const BenchRobot *const bench_robots[];

#ifdef __cplusplus
}
#endif

#endif /* BENCH_ROBOT_H */
