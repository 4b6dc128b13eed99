/*
 * Timing loops over the generated C (generated/c/scara.c), called from bench_pinocchio.cpp.
 *
 * Every loop runs `passes` times over a pool of pre-generated inputs and writes each call's result
 * into that input's slot of an output pool, so no call can be optimised away (scara.c is a separate
 * translation unit and the outputs are checksummed after timing); it returns the elapsed seconds.
 * Optional generated functions are compiled in when bench_config.h (written by harness.py from the
 * generated header) says the header declares them.
 */
#ifndef BENCH_GENERATED_H
#define BENCH_GENERATED_H

#include "bench_config.h"
#include "scara.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The input pool: n rows of q, qd, qdd, tau (joint forces for forward dynamics) and the tool pose
 * (px, py, pz, phi) with its elbow branch, for inverse kinematics; float copies for the float
 * variant; the base parameters beta for the grouped variant. */
typedef struct {
    int n;
    double p[SCARA_NP];
    double *q, *qd, *qdd, *tau, *pose;
    int *elbow;
    float pf[SCARA_NP];
    float *qf, *qdf, *qddf, *outf;
#if BENCH_HAVE_GROUPED
    double beta[SCARA_NG];
#endif
} BenchPool;

/* Monotonic wall clock in seconds. */
double bench_now(void);

/* Fill the float copies (and beta) from the double inputs. */
void bench_pool_derive(BenchPool *pool);

/* Output slots per pool row (the largest output, the 6x4 Jacobian). */
#define BENCH_OUT_STRIDE 24

/* One timing loop of the generated C: passes x pool->n calls, results into out (BENCH_OUT_STRIDE
 * per row; the float variant writes into pool->outf, 4 per row). */
typedef double (*BenchLoop)(const BenchPool *pool, long passes, double *out);

double bench_inverse_dynamics(const BenchPool *pool, long passes, double *out);
double bench_mass_matrix(const BenchPool *pool, long passes, double *out);
double bench_forward_kinematics(const BenchPool *pool, long passes, double *out);
double bench_jacobian(const BenchPool *pool, long passes, double *out);
double bench_nonlinear_effects(const BenchPool *pool, long passes, double *out);
double bench_forward_dynamics(const BenchPool *pool, long passes, double *out);
double bench_inverse_kinematics(const BenchPool *pool, long passes, double *out);
/* The trigonometric floor of inverse dynamics: cos and sin of q2 and q4 alone (double, float). */
double bench_sincos_floor(const BenchPool *pool, long passes, double *out);
double bench_sincos_floor_f(const BenchPool *pool, long passes, double *out);
#if BENCH_HAVE_FLOAT
double bench_inverse_dynamics_f(const BenchPool *pool, long passes, double *out);
#endif
#if BENCH_HAVE_GROUPED
double bench_inverse_dynamics_grouped(const BenchPool *pool, long passes, double *out);
#endif

/* The generated results for pool row i, for the numerical check before timing. */
void bench_eval_inverse_dynamics(const BenchPool *pool, int i, double tau[4]);
void bench_eval_mass_matrix(const BenchPool *pool, int i, double M[16]);
void bench_eval_forward_kinematics(const BenchPool *pool, int i, double T[16]);
void bench_eval_jacobian(const BenchPool *pool, int i, double J[24]);
void bench_eval_nonlinear_effects(const BenchPool *pool, int i, double h[4]);
int bench_eval_forward_dynamics(const BenchPool *pool, int i, double qdd[4]);
int bench_eval_inverse_kinematics(const BenchPool *pool, int i, double q[4]);
#if BENCH_HAVE_FLOAT
void bench_eval_inverse_dynamics_f(const BenchPool *pool, int i, double tau[4]);
#endif
#if BENCH_HAVE_GROUPED
void bench_eval_inverse_dynamics_grouped(const BenchPool *pool, int i, double tau[4]);
#endif

#ifdef __cplusplus
}
#endif

#endif /* BENCH_GENERATED_H */
