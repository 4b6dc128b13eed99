/*
 * Timing loops over any generated robot's inverse dynamics and mass matrix, called from
 * bench_pinocchio.cpp in its per-robot mode (`--robot NAME`).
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

/* The input pool of one robot: n rows of q, qd, qdd (nq each, row-major) and its parameter vector p
 * (np entries, the generated code's order). */
typedef struct {
    int n;
    const double *p;
    const double *q, *qd, *qdd;
} BenchRobotPool;

/* passes x pool->n calls, the result of row i into out + nq * nq * i; returns the elapsed seconds. */
typedef double (*BenchRobotLoop)(const BenchRobotPool *pool, long passes, double *out);
/* The result for pool row i (tau: nq values; M: nq * nq, row-major). */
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
} BenchRobot;

/* Monotonic wall clock in seconds (bench_generated.c). */
double bench_now(void);

/* Every robot built in, then a null pointer (bench_robots.c). */
extern const BenchRobot *const bench_robots[];

#ifdef __cplusplus
}
#endif

#endif /* BENCH_ROBOT_H */
