/*
 * One tree robot's generated code as bench_trees.cpp times it (bench_tree.c, compiled per robot).
 */
#ifndef BENCH_TREE_H
#define BENCH_TREE_H

#ifdef __cplusplus
extern "C" {
#endif

/* n rows of q (nq each), v, a and tau (nv each, tau the joint forces of forward dynamics), and the
 * parameter vector p of the generated code. */
typedef struct {
    int n;
    const double *p;
    const double *q, *v, *a, *tau;
} BenchTreePool;

extern const int bench_tree_nq;
extern const int bench_tree_nv;

/* Row i's tau = inverse_dynamics(q, v, a), M = mass_matrix(q) (nv x nv, row-major) and
 * qdd = forward_dynamics(q, v, force). */
void bench_tree_eval(const BenchTreePool *pool, int i, double *tau, double *mass, double *qdd, const double *force);
/* passes x pool->n calls, row i's result into out; returns the elapsed seconds. */
double bench_tree_inverse_dynamics(const BenchTreePool *pool, long passes, double *out);
double bench_tree_mass_matrix(const BenchTreePool *pool, long passes, double *out);
double bench_tree_forward_dynamics(const BenchTreePool *pool, long passes, double *out);
/* The CasADi peer (casadi_peer.textbook_tree_rnea) where it was built in (bench_tree_has_casadi). */
extern const int bench_tree_has_casadi;
void bench_tree_casadi_eval(const BenchTreePool *pool, int i, double *tau);
double bench_tree_casadi_inverse_dynamics(const BenchTreePool *pool, long passes, double *out);

#ifdef __cplusplus
}
#endif

#endif
