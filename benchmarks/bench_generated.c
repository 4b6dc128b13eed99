/*
 * Timing loops over the generated C: see bench_generated.h. Compiled as C99 with the same flags as
 * generated/c/scara.c and bench_pinocchio.cpp.
 */
#define _POSIX_C_SOURCE 199309L

#include <math.h>
#include <time.h>

#include "bench_generated.h"

double bench_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void bench_pool_derive(BenchPool *pool)
{
    int k;
    for (k = 0; k < SCARA_NP; ++k) {
        pool->pf[k] = (float)pool->p[k];
    }
    for (k = 0; k < 4 * pool->n; ++k) {
        pool->qf[k] = (float)pool->q[k];
        pool->qdf[k] = (float)pool->qd[k];
        pool->qddf[k] = (float)pool->qdd[k];
    }
#if BENCH_HAVE_GROUPED
    scara_grouped_parameters(pool->p, pool->beta);
#endif
}

/* passes x n calls of BODY, with i the pool row, r4 = 4 i its vector offset and o its output slot. */
#define BENCH_LOOP(NAME, BODY)                                                                   \
    double NAME(const BenchPool *b, long passes, double *out)                                    \
    {                                                                                            \
        long r;                                                                                  \
        int i;                                                                                   \
        const double t0 = bench_now();                                                           \
        for (r = 0; r < passes; ++r) {                                                           \
            for (i = 0; i < b->n; ++i) {                                                         \
                const int r4 = 4 * i;                                                            \
                double *o = out + BENCH_OUT_STRIDE * i;                                          \
                BODY;                                                                            \
            }                                                                                    \
        }                                                                                        \
        (void)out;                                                                               \
        return bench_now() - t0;                                                                 \
    }

BENCH_LOOP(bench_inverse_dynamics, scara_inverse_dynamics(b->p, b->q + r4, b->qd + r4, b->qdd + r4, o))
BENCH_LOOP(bench_mass_matrix, scara_mass_matrix(b->p, b->q + r4, o))
BENCH_LOOP(bench_forward_kinematics, scara_forward_kinematics(b->p, b->q + r4, o))
BENCH_LOOP(bench_jacobian, scara_jacobian(b->p, b->q + r4, o))
BENCH_LOOP(bench_nonlinear_effects, scara_nonlinear_effects(b->p, b->q + r4, b->qd + r4, o))
BENCH_LOOP(bench_forward_dynamics, o[4] = scara_forward_dynamics(b->p, b->q + r4, b->qd + r4, b->tau + r4, o))
BENCH_LOOP(bench_inverse_kinematics, o[4] = scara_inverse_kinematics(b->p, b->pose + r4, b->elbow[i], o))
/* the angles are read before any store, so that the compiler may pair each sin with its cos in one
 * sincos call, as it does in scara.c */
BENCH_LOOP(bench_sincos_floor,
           const double q2 = b->q[r4 + 1]; const double q4 = b->q[r4 + 3];
           o[0] = cos(q2); o[1] = sin(q2); o[2] = cos(q4); o[3] = sin(q4))
BENCH_LOOP(bench_sincos_floor_f,
           const float q2 = b->qf[r4 + 1]; const float q4 = b->qf[r4 + 3]; float *f = b->outf + r4;
           f[0] = cosf(q2); f[1] = sinf(q2); f[2] = cosf(q4); f[3] = sinf(q4); (void)o)
#if BENCH_HAVE_FLOAT
BENCH_LOOP(bench_inverse_dynamics_f,
           scara_inverse_dynamics_f(b->pf, b->qf + r4, b->qdf + r4, b->qddf + r4, b->outf + r4); (void)o)
#endif
#if BENCH_HAVE_GROUPED
BENCH_LOOP(bench_inverse_dynamics_grouped,
           scara_inverse_dynamics_grouped(b->beta, b->q + r4, b->qd + r4, b->qdd + r4, o))
#endif

void bench_eval_inverse_dynamics(const BenchPool *b, int i, double tau[4])
{
    scara_inverse_dynamics(b->p, b->q + 4 * i, b->qd + 4 * i, b->qdd + 4 * i, tau);
}

void bench_eval_mass_matrix(const BenchPool *b, int i, double M[16])
{
    scara_mass_matrix(b->p, b->q + 4 * i, M);
}

void bench_eval_forward_kinematics(const BenchPool *b, int i, double T[16])
{
    scara_forward_kinematics(b->p, b->q + 4 * i, T);
}

void bench_eval_jacobian(const BenchPool *b, int i, double J[24])
{
    scara_jacobian(b->p, b->q + 4 * i, J);
}

void bench_eval_nonlinear_effects(const BenchPool *b, int i, double h[4])
{
    scara_nonlinear_effects(b->p, b->q + 4 * i, b->qd + 4 * i, h);
}

int bench_eval_forward_dynamics(const BenchPool *b, int i, double qdd[4])
{
    return scara_forward_dynamics(b->p, b->q + 4 * i, b->qd + 4 * i, b->tau + 4 * i, qdd);
}

int bench_eval_inverse_kinematics(const BenchPool *b, int i, double q[4])
{
    return scara_inverse_kinematics(b->p, b->pose + 4 * i, b->elbow[i], q);
}

#if BENCH_HAVE_FLOAT
void bench_eval_inverse_dynamics_f(const BenchPool *b, int i, double tau[4])
{
    float t[4];
    int k;
    scara_inverse_dynamics_f(b->pf, b->qf + 4 * i, b->qdf + 4 * i, b->qddf + 4 * i, t);
    for (k = 0; k < 4; ++k) {
        tau[k] = (double)t[k];
    }
}
#endif

#if BENCH_HAVE_GROUPED
void bench_eval_inverse_dynamics_grouped(const BenchPool *b, int i, double tau[4])
{
    scara_inverse_dynamics_grouped(b->beta, b->q + 4 * i, b->qd + 4 * i, b->qdd + 4 * i, tau);
}
#endif
