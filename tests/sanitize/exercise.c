/*
 * Calls every function of generated/c/scara.h with valid inputs, boundary inputs, NaN and
 * infinite inputs, the paper's parameters (singular mass matrix), unreachable poses and bad elbow
 * values, and checks the return codes and that outputs are left untouched on failure.
 *
 * Built by tests/test_sanitizers.py with -fsanitize=address,undefined -fno-sanitize-recover=all
 * under gcc and clang. Every argument is passed in a heap block of exactly its documented size,
 * so AddressSanitizer reports any access past an array; inputs are checked to be left unchanged.
 * Prints "exercise: N checks, F failed" and exits non-zero if a check failed.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scara.h"

static int checks = 0, failures = 0;

static void check(int ok, const char *what, const char *context, int line)
{
    ++checks;
    if (!ok) {
        ++failures;
        fprintf(stderr, "exercise.c:%d: FAILED %s [%s]\n", line, what, context);
    }
}
#define CHECK(cond, context) check((cond) != 0, #cond, (context), __LINE__)

/* A value no function computes, to tell an untouched output from a written one. */
static const double SENTINEL = -7.0e77;

/* ---------------------------------------------------------------------------------------- */
/* exactly sized heap copies of every argument                                               */
/* ---------------------------------------------------------------------------------------- */

static double *copy(const double *src, size_t n)
{
    double *dst = malloc(n * sizeof *dst);
    if (dst == NULL) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    memcpy(dst, src, n * sizeof *dst);
    return dst;
}

static double *blank(size_t n)
{
    double *dst = malloc(n * sizeof *dst);
    size_t i;
    if (dst == NULL) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    for (i = 0; i < n; ++i) {
        dst[i] = SENTINEL;
    }
    return dst;
}

/* Frees an input copy after checking that the callee did not write to it. */
static void release_input(double *heap, const double *original, size_t n, const char *context)
{
    CHECK(memcmp(heap, original, n * sizeof *heap) == 0, context);
    free(heap);
}

/* Copies a heap output back to the caller and frees it. */
static void release_output(double *heap, double *out, size_t n)
{
    memcpy(out, heap, n * sizeof *heap);
    free(heap);
}

static int untouched(const double *out, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        if (memcmp(&out[i], &SENTINEL, sizeof SENTINEL) != 0) {
            return 0;
        }
    }
    return 1;
}

static int all_finite(const double *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* ---------------------------------------------------------------------------------------- */
/* one wrapper per generated function                                                        */
/* ---------------------------------------------------------------------------------------- */

static void fk(const double *p, const double q[4], double T[16])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hT = blank(16);
    scara_forward_kinematics(hp, hq, hT);
    release_input(hp, p, SCARA_NP, "fk p");
    release_input(hq, q, 4, "fk q");
    release_output(hT, T, 16);
}

static void jacobian(const double *p, const double q[4], double J[24])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hJ = blank(24);
    scara_jacobian(hp, hq, hJ);
    release_input(hp, p, SCARA_NP, "jacobian p");
    release_input(hq, q, 4, "jacobian q");
    release_output(hJ, J, 24);
}

static void inverse_dynamics(const double *p, const double q[4], const double qd[4], const double qdd[4],
                             double tau[4])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hqd = copy(qd, 4), *hqdd = copy(qdd, 4), *ht = blank(4);
    scara_inverse_dynamics(hp, hq, hqd, hqdd, ht);
    release_input(hp, p, SCARA_NP, "inverse_dynamics p");
    release_input(hq, q, 4, "inverse_dynamics q");
    release_input(hqd, qd, 4, "inverse_dynamics qd");
    release_input(hqdd, qdd, 4, "inverse_dynamics qdd");
    release_output(ht, tau, 4);
}

static void mass_matrix(const double *p, const double q[4], double M[16])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hM = blank(16);
    scara_mass_matrix(hp, hq, hM);
    release_input(hp, p, SCARA_NP, "mass_matrix p");
    release_input(hq, q, 4, "mass_matrix q");
    release_output(hM, M, 16);
}

static void nonlinear_effects(const double *p, const double q[4], const double qd[4], double h[4])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hqd = copy(qd, 4), *hh = blank(4);
    scara_nonlinear_effects(hp, hq, hqd, hh);
    release_input(hp, p, SCARA_NP, "nonlinear_effects p");
    release_input(hq, q, 4, "nonlinear_effects q");
    release_input(hqd, qd, 4, "nonlinear_effects qd");
    release_output(hh, h, 4);
}

static void gravity(const double *p, const double q[4], double g[4])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hg = blank(4);
    scara_gravity(hp, hq, hg);
    release_input(hp, p, SCARA_NP, "gravity p");
    release_input(hq, q, 4, "gravity q");
    release_output(hg, g, 4);
}

static void grouped_parameters(const double *p, double beta[SCARA_NG])
{
    double *hp = copy(p, SCARA_NP), *hb = blank(SCARA_NG);
    scara_grouped_parameters(hp, hb);
    release_input(hp, p, SCARA_NP, "grouped_parameters p");
    release_output(hb, beta, SCARA_NG);
}

static void inverse_dynamics_grouped(const double beta[SCARA_NG], const double q[4], const double qd[4],
                                     const double qdd[4], double tau[4])
{
    double *hb = copy(beta, SCARA_NG), *hq = copy(q, 4), *hqd = copy(qd, 4), *hqdd = copy(qdd, 4), *ht = blank(4);
    scara_inverse_dynamics_grouped(hb, hq, hqd, hqdd, ht);
    release_input(hb, beta, SCARA_NG, "grouped beta");
    release_input(hq, q, 4, "grouped q");
    release_input(hqd, qd, 4, "grouped qd");
    release_input(hqdd, qdd, 4, "grouped qdd");
    release_output(ht, tau, 4);
}

static void inverse_dynamics_f(const double *p, const double q[4], const double qd[4], const double qdd[4],
                               double tau[4])
{
    float *hp = malloc(SCARA_NP * sizeof *hp), *hq = malloc(4 * sizeof *hq), *hqd = malloc(4 * sizeof *hqd);
    float *hqdd = malloc(4 * sizeof *hqdd), *ht = malloc(4 * sizeof *ht);
    int i;
    if (!hp || !hq || !hqd || !hqdd || !ht) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    for (i = 0; i < SCARA_NP; ++i) {
        hp[i] = (float)p[i];
    }
    for (i = 0; i < 4; ++i) {
        hq[i] = (float)q[i];
        hqd[i] = (float)qd[i];
        hqdd[i] = (float)qdd[i];
    }
    scara_inverse_dynamics_f(hp, hq, hqd, hqdd, ht);
    for (i = 0; i < 4; ++i) {
        tau[i] = ht[i];
    }
    free(hp);
    free(hq);
    free(hqd);
    free(hqdd);
    free(ht);
}

static int inverse_kinematics(const double *p, const double pose[4], int elbow, double q[4])
{
    double *hp = copy(p, SCARA_NP), *hpose = copy(pose, 4), *hq = blank(4);
    int code = scara_inverse_kinematics(hp, hpose, elbow, hq);
    release_input(hp, p, SCARA_NP, "inverse_kinematics p");
    release_input(hpose, pose, 4, "inverse_kinematics pose");
    release_output(hq, q, 4);
    return code;
}

static int inverse_kinematics_numeric(const double *p, const double T[16], const double q0[4], int restarts,
                                      double q[4])
{
    double *hp = copy(p, SCARA_NP), *hT = copy(T, 16), *hq0 = copy(q0, 4), *hq = blank(4);
    int code = scara_inverse_kinematics_numeric(hp, hT, hq0, 1e-10, 1000, restarts, hq);
    release_input(hp, p, SCARA_NP, "inverse_kinematics_numeric p");
    release_input(hT, T, 16, "inverse_kinematics_numeric T");
    release_input(hq0, q0, 4, "inverse_kinematics_numeric q0");
    release_output(hq, q, 4);
    return code;
}

static int forward_dynamics(const double *p, const double q[4], const double qd[4], const double tau[4],
                            double qdd[4])
{
    double *hp = copy(p, SCARA_NP), *hq = copy(q, 4), *hqd = copy(qd, 4), *ht = copy(tau, 4), *hqdd = blank(4);
    int code = scara_forward_dynamics(hp, hq, hqd, ht, hqdd);
    release_input(hp, p, SCARA_NP, "forward_dynamics p");
    release_input(hq, q, 4, "forward_dynamics q");
    release_input(hqd, qd, 4, "forward_dynamics qd");
    release_input(ht, tau, 4, "forward_dynamics tau");
    release_output(hqdd, qdd, 4);
    return code;
}

static int check_parameters(const double *p, int *bad_link)
{
    double *hp = copy(p, SCARA_NP);
    int *hb = NULL, code;
    if (bad_link != NULL) {
        hb = malloc(sizeof *hb);
        if (hb == NULL) {
            exit(2);
        }
        *hb = -1;
    }
    code = scara_check_parameters(hp, hb);
    release_input(hp, p, SCARA_NP, "check_parameters p");
    if (bad_link != NULL) {
        *bad_link = *hb;
        free(hb);
    }
    return code;
}

static void paper_params(double l1, double l2, double l3, double d2, double m1, double m2, double m3,
                         double m4, double p[SCARA_NP])
{
    double *hp = blank(SCARA_NP);
    scara_paper_params(l1, l2, l3, d2, m1, m2, m3, m4, 9.81, hp);
    CHECK(all_finite(hp, SCARA_NP), "paper_params writes every entry");
    release_output(hp, p, SCARA_NP);
}

/* ---------------------------------------------------------------------------------------- */
/* inputs                                                                                    */
/* ---------------------------------------------------------------------------------------- */

static unsigned long lcg_state = 20261214UL;

/* A deterministic uniform number in [lo, hi). */
static double uniform(double lo, double hi)
{
    lcg_state = (lcg_state * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return lo + (hi - lo) * ((double)lcg_state / 2147483648.0);
}

/* The paper's robot made physically regular: every link has a full, non-degenerate inertia,
 * armature, friction and an offset centre of mass. */
static void physical_params(double p[SCARA_NP])
{
    paper_params(0.35, 0.3, 0.2, 0.1, 10.0, 5.0, 0.5, 0.5, p);
    p[SCARA_P_IXX1] = 0.002;
    p[SCARA_P_IXX2] = 0.001;
    p[SCARA_P_IXY2] = 0.0005;
    p[SCARA_P_IXX3] = 0.004;
    p[SCARA_P_IYY3] = 0.004;
    p[SCARA_P_IZZ3] = 0.0005;
    p[SCARA_P_IXX4] = 0.0002;
    p[SCARA_P_IYY4] = 0.0003;
    p[SCARA_P_IZZ4] = 0.0004;
    p[SCARA_P_IXZ4] = 0.00001;
    p[SCARA_P_CY1] = 0.01;
    p[SCARA_P_CY2] = -0.02;
    p[SCARA_P_CX4] = 0.01;
    p[SCARA_P_CY4] = 0.005;
    p[SCARA_P_FV1] = 0.3;
    p[SCARA_P_FC2] = 0.2;
    p[SCARA_P_FV3] = 1.0;
    p[SCARA_P_FC4] = 0.05;
    p[SCARA_P_IA1] = 0.05;
    p[SCARA_P_IA2] = 0.03;
    p[SCARA_P_IA3] = 0.01;
    p[SCARA_P_IA4] = 0.002;
}

static double max_abs_diff(const double *a, const double *b, size_t n)
{
    double m = 0.0;
    size_t i;
    for (i = 0; i < n; ++i) {
        m = fmax(m, fabs(a[i] - b[i]));
    }
    return m;
}

static double max_abs(const double *a, size_t n)
{
    double m = 0.0;
    size_t i;
    for (i = 0; i < n; ++i) {
        m = fmax(m, fabs(a[i]));
    }
    return m;
}

static double wrap(double a)
{
    return remainder(a, 2.0 * 3.14159265358979323846);
}

/* ---------------------------------------------------------------------------------------- */
/* scenarios                                                                                 */
/* ---------------------------------------------------------------------------------------- */

/* Valid inputs: identities between the functions, and FK(IK(pose)) = pose on both branches. */
static void valid_inputs(void)
{
    double p[SCARA_NP], beta[SCARA_NG];
    int k, bad = -1;
    physical_params(p);
    CHECK(check_parameters(p, &bad) == SCARA_OK && bad == 0, "regular parameters are physical");
    CHECK(check_parameters(p, NULL) == SCARA_OK, "bad_link may be NULL");
    grouped_parameters(p, beta);
    CHECK(all_finite(beta, SCARA_NG), "grouped_parameters");
    for (k = 0; k < 200; ++k) {
        double q[4], qd[4], qdd[4], zero[4] = {0.0, 0.0, 0.0, 0.0};
        double T[16], J[24], M[16], h[4], g[4], tau[4], tau0[4], tau_b[4], tau_f[4], back[4], Mq[4];
        double pose[4], sol[4], T2[16], scale;
        int i, j, elbow;
        q[0] = uniform(-3.2, 3.2);
        q[1] = (k % 10 == 0) ? 0.0 : (k % 10 == 1) ? 3.14159265358979323846 : uniform(-3.2, 3.2);
        q[2] = uniform(-0.3, 0.3);
        q[3] = uniform(-3.2, 3.2);
        for (i = 0; i < 4; ++i) {
            qd[i] = uniform(-5.0, 5.0) * ((k % 3 == 0) ? 100.0 : 1.0);
            qdd[i] = uniform(-10.0, 10.0);
        }
        fk(p, q, T);
        jacobian(p, q, J);
        mass_matrix(p, q, M);
        nonlinear_effects(p, q, qd, h);
        gravity(p, q, g);
        inverse_dynamics(p, q, qd, qdd, tau);
        inverse_dynamics(p, q, zero, zero, tau0);
        inverse_dynamics_grouped(beta, q, qd, qdd, tau_b);
        inverse_dynamics_f(p, q, qd, qdd, tau_f);
        CHECK(all_finite(T, 16) && all_finite(J, 24) && all_finite(M, 16), "finite kinematics and M");
        CHECK(all_finite(h, 4) && all_finite(g, 4) && all_finite(tau, 4) && all_finite(tau_f, 4), "finite forces");
        for (i = 0; i < 4; ++i) {
            Mq[i] = h[i];
            for (j = 0; j < 4; ++j) {
                Mq[i] += M[4 * i + j] * qdd[j];
                CHECK(M[4 * i + j] == M[4 * j + i], "M symmetric");
            }
        }
        scale = max_abs(tau, 4) + max_abs(h, 4) + max_abs(M, 16) * max_abs(qdd, 4);
        CHECK(max_abs_diff(Mq, tau, 4) <= 1e-12 * scale, "tau = M qdd + h");
        CHECK(max_abs_diff(tau_b, tau, 4) <= 1e-12 * scale, "grouped = full");
        CHECK(max_abs_diff(tau_f, tau, 4) <= 1e-4 * scale, "float variant");
        CHECK(max_abs_diff(g, tau0, 4) <= 1e-12 * (max_abs(g, 4) + 1.0), "gravity = tau(q, 0, 0)");
        CHECK(forward_dynamics(p, q, qd, tau, back) == SCARA_OK, "forward_dynamics regular");
        CHECK(max_abs_diff(back, qdd, 4) <= 1e-9 * (max_abs(qdd, 4) + 1.0), "forward(inverse(qdd)) = qdd");
        pose[0] = T[3];
        pose[1] = T[7];
        pose[2] = T[11];
        pose[3] = atan2(T[4], T[0]);
        for (elbow = -1; elbow <= 1; elbow += 2) {
            CHECK(inverse_kinematics(p, pose, elbow, sol) == SCARA_OK, "IK of a reached pose");
            CHECK(elbow * sin(sol[1]) >= -1e-15 && fabs(sol[3]) <= 3.14159265358979323846, "branch and wrap");
            fk(p, sol, T2);
            CHECK(fabs(T2[3] - pose[0]) <= 1e-12 && fabs(T2[7] - pose[1]) <= 1e-12 && fabs(T2[11] - pose[2]) <= 1e-12,
                  "FK(IK(pose)) = pose");
            CHECK(fabs(wrap(atan2(T2[4], T2[0]) - pose[3])) <= 1e-12, "FK(IK(pose)) yaw");
        }
        {
            const double far[4] = {q[0] + 2.5, q[1] - 2.0, q[2], q[3] + 3.0}; /* restarted when it stalls */
            CHECK(inverse_kinematics_numeric(p, T, far, 10, sol) == SCARA_OK, "numeric IK of a reached pose");
            fk(p, sol, T2);
            CHECK(max_abs_diff(T2, T, 16) <= 1e-9 * (max_abs(T, 16) + 1.0), "FK(numeric IK(T)) = T");
        }
    }
}

/* Boundary inputs: exactly on the annulus, rounding outside it, the base singularity, zeros,
 * subnormals, huge angles and rates. */
static void boundary_inputs(void)
{
    double p[SCARA_NP], q[4], T[16], M[16], h[4], tau[4], out[4], sol_up[4], sol_down[4];
    double zero[4] = {0.0, 0.0, 0.0, 0.0}, tiny[4], huge_q[4], huge_qd[4], big_tau[4];
    double stretched[4] = {0.0, 0.75, -0.3, 0.5}, folded[4] = {0.25, 0.0, -0.3, 0.5};
    double just_out[4] = {0.0, 0.0, -0.3, 0.5}, base[4] = {0.0, -0.0, -0.2, 1.0};
    int i, bad;
    physical_params(p);
    p[SCARA_P_L1] = 0.25; /* lengths exact in binary: the poses above lie exactly on the boundary */
    p[SCARA_P_L2] = 0.5;
    CHECK(inverse_kinematics(p, stretched, 1, sol_up) == SCARA_OK, "stretched, elbow +1");
    CHECK(inverse_kinematics(p, stretched, -1, sol_down) == SCARA_OK, "stretched, elbow -1");
    CHECK(sol_up[1] == 0.0 && sol_down[1] == 0.0 && max_abs_diff(sol_up, sol_down, 4) == 0.0, "branches coincide");
    CHECK(inverse_kinematics(p, folded, 1, sol_up) == SCARA_OK, "folded, elbow +1");
    CHECK(inverse_kinematics(p, folded, -1, sol_down) == SCARA_OK, "folded, elbow -1");
    CHECK(fabs(sol_up[1]) == 3.14159265358979323846 && fabs(sol_down[1]) == 3.14159265358979323846, "folded pi");
    for (i = 0; i < 4; ++i) {
        CHECK(fabs(wrap(sol_up[i] - sol_down[i])) <= 1e-15, "folded branches coincide modulo 2 pi");
    }
    just_out[1] = 0.75 * (1.0 + 4.0 * DBL_EPSILON);
    CHECK(inverse_kinematics(p, just_out, 1, out) == SCARA_OK && out[1] == 0.0, "rounding outside is clamped");
    just_out[1] = 0.75 * (1.0 + 1e-6);
    CHECK(inverse_kinematics(p, just_out, 1, out) == SCARA_UNREACHABLE && untouched(out, 4), "1e-6 outside");
    p[SCARA_P_L1] = p[SCARA_P_L2] = 0.3;
    for (i = -1; i <= 1; i += 2) {
        CHECK(inverse_kinematics(p, base, i, out) == SCARA_OK, "r = 0 with l1 = l2");
        CHECK(out[0] == 0.0 && fabs(out[1]) == 3.14159265358979323846, "theta1 = atan2(0, 0) = 0");
    }
    for (i = 0; i < 4; ++i) {
        tiny[i] = DBL_MIN / 4.0; /* subnormal */
        huge_q[i] = (i == 2) ? 1e3 : 1e300;
        huge_qd[i] = 1e200;
        big_tau[i] = DBL_MAX;
    }
    CHECK(inverse_kinematics(p, tiny, 1, out) == SCARA_OK && out[0] == 0.0, "subnormal pose next to the base");
    physical_params(p);
    fk(p, huge_q, T);
    mass_matrix(p, huge_q, M);
    CHECK(all_finite(T, 16) && all_finite(M, 16), "huge angles give finite T and M");
    nonlinear_effects(p, zero, huge_qd, h); /* overflows to inf, but must not be undefined behaviour */
    inverse_dynamics(p, tiny, tiny, tiny, tau);
    CHECK(all_finite(tau, 4), "subnormal state");
    CHECK(forward_dynamics(p, zero, huge_qd, zero, out) != SCARA_OK && untouched(out, 4), "overflowing bias");
    CHECK(forward_dynamics(p, zero, zero, big_tau, out) != SCARA_OK && untouched(out, 4), "overflowing qdd");
    CHECK(forward_dynamics(p, huge_q, zero, zero, out) == SCARA_OK && all_finite(out, 4), "huge angles");
    q[0] = -0.0;
    q[1] = -0.0;
    q[2] = -0.0;
    q[3] = -0.0;
    CHECK(forward_dynamics(p, q, q, q, out) == SCARA_OK && all_finite(out, 4), "negative zeros");
    bad = -1;
    p[SCARA_P_M2] = -0.0;
    CHECK(check_parameters(p, &bad) == SCARA_NON_PHYSICAL && bad == 2, "mass -0 is not positive");
}

/* NaN and infinite entries in every argument of every function. */
static void non_finite_inputs(void)
{
    const double bads[3] = {NAN, INFINITY, -INFINITY};
    double p[SCARA_NP], good_p[SCARA_NP], beta[SCARA_NG], T[16], J[24], M[16], h[4], g[4], tau[4], out[4];
    double pose[4] = {0.4, 0.2, -0.3, 0.5}, q[4] = {0.1, 0.2, 0.05, 0.3}, qd[4] = {1, 2, 3, 4};
    double tau_in[4] = {1, 1, 1, 1};
    int b, k, bad;
    physical_params(good_p);
    for (b = 0; b < 3; ++b) {
        for (k = 0; k < 4; ++k) {
            double x[4];
            memcpy(x, pose, sizeof x);
            x[k] = bads[b];
            CHECK(inverse_kinematics(good_p, x, 1, out) == SCARA_INVALID_INPUT && untouched(out, 4), "IK pose");
            memcpy(x, q, sizeof x);
            x[k] = bads[b];
            CHECK(forward_dynamics(good_p, x, qd, tau_in, out) == SCARA_INVALID_INPUT && untouched(out, 4), "FD q");
            CHECK(forward_dynamics(good_p, q, x, tau_in, out) == SCARA_INVALID_INPUT && untouched(out, 4), "FD qd");
            CHECK(forward_dynamics(good_p, q, qd, x, out) == SCARA_INVALID_INPUT && untouched(out, 4), "FD tau");
            /* the void functions do not check, but must not misbehave */
            fk(good_p, x, T);
            jacobian(good_p, x, J);
            mass_matrix(good_p, x, M);
            gravity(good_p, x, g);
            nonlinear_effects(good_p, q, x, h);
            inverse_dynamics(good_p, q, qd, x, tau);
            inverse_dynamics_f(good_p, x, qd, q, tau);
        }
        for (k = 0; k < SCARA_NP; ++k) {
            memcpy(p, good_p, sizeof p);
            p[k] = bads[b];
            bad = -1;
            CHECK(check_parameters(p, &bad) == SCARA_INVALID_INPUT && bad == 0, "check_parameters non-finite");
            CHECK(inverse_kinematics(p, pose, -1, out) == SCARA_INVALID_INPUT && untouched(out, 4), "IK p");
            CHECK(forward_dynamics(p, q, qd, tau_in, out) == SCARA_INVALID_INPUT && untouched(out, 4), "FD p");
            grouped_parameters(p, beta);
            inverse_dynamics_grouped(beta, q, qd, q, tau);
            inverse_dynamics(p, q, qd, q, tau);
        }
    }
}

/* Singular and indefinite mass matrices: the paper's parameters and variants. */
static void singular_mass_matrix(void)
{
    double p[SCARA_NP], M[16], out[4], q[4] = {0.1, 0.2, 0.05, 0.3}, qd[4] = {1, -2, 0.5, 3};
    double tau[4] = {1, 2, 3, 4}, zeros[SCARA_NP];
    int code, bad = -1, i;
    paper_params(0.35, 0.3, 0.2, 0.1, 10.0, 5.0, 0.5, 0.5, p);
    mass_matrix(p, q, M);
    CHECK(M[15] == 0.0, "paper: link 4 has no inertia");
    CHECK(forward_dynamics(p, q, qd, tau, out) == SCARA_SINGULAR && untouched(out, 4), "paper parameters");
    /* the paper's thin rods are physical; the code must at least be a documented one */
    code = check_parameters(p, &bad);
    CHECK((code == SCARA_OK && bad == 0) || (code == SCARA_NON_PHYSICAL && bad >= 1 && bad <= 4),
          "check_parameters of the paper's parameters returns a documented code");
    p[SCARA_P_IA4] = 1e-14;
    CHECK(forward_dynamics(p, q, qd, tau, out) == SCARA_SINGULAR && untouched(out, 4), "ill-conditioned");
    p[SCARA_P_IA4] = -1e-3;
    CHECK(forward_dynamics(p, q, qd, tau, out) == SCARA_SINGULAR && untouched(out, 4), "indefinite");
    p[SCARA_P_IA4] = 1e-3;
    CHECK(forward_dynamics(p, q, qd, tau, out) == SCARA_OK && all_finite(out, 4), "paper + armature");
    for (i = 0; i < SCARA_NP; ++i) {
        zeros[i] = 0.0;
    }
    CHECK(forward_dynamics(zeros, q, qd, tau, out) == SCARA_SINGULAR && untouched(out, 4), "all-zero parameters");
    CHECK(inverse_kinematics(zeros, q, 1, out) == SCARA_UNREACHABLE && untouched(out, 4), "zero lengths");
    bad = -1;
    CHECK(check_parameters(zeros, &bad) == SCARA_NON_PHYSICAL && bad == 1, "zero masses");
}

/* Poses outside the annulus, and elbow values other than +-1. */
static void unreachable_and_bad_elbow(void)
{
    const int elbows[5] = {0, 2, -2, INT_MAX, INT_MIN};
    const double radii[5] = {0.66, 1.0, 1e200, 0.049, 0.0};
    double p[SCARA_NP], out[4], pose[4] = {0.4, 0.2, -0.3, 0.5};
    int i, e, bad;
    physical_params(p); /* annulus [0.05, 0.65] */
    for (i = 0; i < 5; ++i) {
        double far[4];
        far[0] = radii[i] * 0.6;
        far[1] = -radii[i] * 0.8;
        far[2] = -0.2;
        far[3] = 0.0;
        for (e = -1; e <= 1; e += 2) {
            CHECK(inverse_kinematics(p, far, e, out) == SCARA_UNREACHABLE && untouched(out, 4), "unreachable");
        }
    }
    for (i = 0; i < 5; ++i) {
        CHECK(inverse_kinematics(p, pose, elbows[i], out) == SCARA_INVALID_INPUT && untouched(out, 4), "bad elbow");
    }
    for (i = 1; i <= 4; ++i) {
        physical_params(p);
        p[SCARA_P_M1 + (i - 1) * (SCARA_P_M2 - SCARA_P_M1)] = -1.0;
        bad = -1;
        CHECK(check_parameters(p, &bad) == SCARA_NON_PHYSICAL && bad == i, "negative mass names its link");
    }
    physical_params(p);
    p[SCARA_P_IXY3] = 1.0;
    bad = -1;
    CHECK(check_parameters(p, &bad) == SCARA_NON_PHYSICAL && bad == 3, "inertia not positive semi-definite");
}

int main(void)
{
    valid_inputs();
    boundary_inputs();
    non_finite_inputs();
    singular_mass_matrix();
    unreachable_and_bad_elbow();
    printf("exercise: %d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
