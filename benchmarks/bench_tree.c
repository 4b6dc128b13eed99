/*
 * Timing loops over one tree robot's generated inverse dynamics, mass matrix and forward dynamics,
 * called from bench_trees.cpp (`make bench-trees`, benchmarks/trees.py).
 *
 * Compiled once per robot with -DBENCH_TREE=name -DBENCH_TREE_HEADER="name.h" -DBENCH_TREE_NQ=..
 * -DBENCH_TREE_NV=.. (trees.py reads them from the header); the generated NAME.c is its own
 * translation unit, so each call is a real call, as bench_robot.c calls a chain's. With
 * -DBENCH_TREE_CASADI_W=size (the work vector of casadi_peer.textbook_tree_rnea, trees.py), its
 * CasADi-generated C NAME_casadi_rnea (its own translation unit, the same flags) is timed too.
 */
#define _POSIX_C_SOURCE 199309L
#include <time.h>

#include BENCH_TREE_HEADER
#include "bench_tree.h"

#define BENCH_CAT(a, b) a##_##b
#define BENCH_NAME(a, b) BENCH_CAT(a, b)
#define BENCH_FN(x) BENCH_NAME(BENCH_TREE, x)

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

const int bench_tree_nq = BENCH_TREE_NQ;
const int bench_tree_nv = BENCH_TREE_NV;

void bench_tree_eval(const BenchTreePool *pool, int i, double *tau, double *mass, double *qdd, const double *force)
{
    const double *q = pool->q + (long)i * BENCH_TREE_NQ;
    const double *v = pool->v + (long)i * BENCH_TREE_NV;
    const double *a = pool->a + (long)i * BENCH_TREE_NV;
    BENCH_FN(inverse_dynamics)(pool->p, q, v, a, tau);
    BENCH_FN(mass_matrix)(pool->p, q, mass);
    (void)BENCH_FN(forward_dynamics)(pool->p, q, v, force, qdd);
}

double bench_tree_inverse_dynamics(const BenchTreePool *pool, long passes, double *out)
{
    const double t0 = seconds();
    for (long k = 0; k < passes; ++k)
        for (int i = 0; i < pool->n; ++i)
            BENCH_FN(inverse_dynamics)(pool->p, pool->q + (long)i * BENCH_TREE_NQ, pool->v + (long)i * BENCH_TREE_NV,
                                       pool->a + (long)i * BENCH_TREE_NV, out + (long)i * BENCH_TREE_NV);
    return seconds() - t0;
}

double bench_tree_mass_matrix(const BenchTreePool *pool, long passes, double *out)
{
    const double t0 = seconds();
    for (long k = 0; k < passes; ++k)
        for (int i = 0; i < pool->n; ++i)
            BENCH_FN(mass_matrix)(pool->p, pool->q + (long)i * BENCH_TREE_NQ,
                                  out + (long)i * BENCH_TREE_NV * BENCH_TREE_NV);
    return seconds() - t0;
}

double bench_tree_forward_dynamics(const BenchTreePool *pool, long passes, double *out)
{
    const double t0 = seconds();
    for (long k = 0; k < passes; ++k)
        for (int i = 0; i < pool->n; ++i)
            (void)BENCH_FN(forward_dynamics)(pool->p, pool->q + (long)i * BENCH_TREE_NQ,
                                             pool->v + (long)i * BENCH_TREE_NV, pool->tau + (long)i * BENCH_TREE_NV,
                                             out + (long)i * BENCH_TREE_NV);
    return seconds() - t0;
}

#ifdef BENCH_TREE_CASADI_W
/* CasADi's generated entry point (casadi_int is long long int in its C): inputs q, v, a, p */
int BENCH_FN(casadi_rnea)(const double **arg, double **res, long long *iw, double *w, int mem);
static double casadi_work[BENCH_TREE_CASADI_W > 0 ? BENCH_TREE_CASADI_W : 1];

static void casadi_call(const BenchTreePool *pool, int i, double *tau)
{
    const double *arg[4] = {pool->q + (long)i * BENCH_TREE_NQ, pool->v + (long)i * BENCH_TREE_NV,
                            pool->a + (long)i * BENCH_TREE_NV, pool->p};
    double *res[1] = {tau};
    BENCH_FN(casadi_rnea)(arg, res, 0, casadi_work, 0);
}

const int bench_tree_has_casadi = 1;

void bench_tree_casadi_eval(const BenchTreePool *pool, int i, double *tau) { casadi_call(pool, i, tau); }

double bench_tree_casadi_inverse_dynamics(const BenchTreePool *pool, long passes, double *out)
{
    const double t0 = seconds();
    for (long k = 0; k < passes; ++k)
        for (int i = 0; i < pool->n; ++i)
            casadi_call(pool, i, out + (long)i * BENCH_TREE_NV);
    return seconds() - t0;
}
#else
const int bench_tree_has_casadi = 0;

void bench_tree_casadi_eval(const BenchTreePool *pool, int i, double *tau)
{
    (void)pool;
    (void)i;
    (void)tau;
}

double bench_tree_casadi_inverse_dynamics(const BenchTreePool *pool, long passes, double *out)
{
    (void)pool;
    (void)passes;
    (void)out;
    return 0.0;
}
#endif
