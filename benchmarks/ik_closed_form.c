/* The generated closed-form inverse kinematics, every branch, timed in a loop over a pool of poses:
 * built by benchmarks/ik_closed_form.py into a shared library with the robot's generated C and
 * called through ctypes, so that the loop (not Python) is what is timed. Compiled with
 * -DIK_ALL=NAME_inverse_kinematics_all -DIK_HEADER="NAME.h" -DIK_NQ=NAME_NQ
 * -DIK_SOLUTIONS=NAME_IK_SOLUTIONS. */
#define _POSIX_C_SOURCE 199309L
#include <stdlib.h>
#include <time.h>

#include IK_HEADER

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

static int ascending(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The median over `reps` passes of the mean time per solve (ns) of IK_ALL on `rows` poses T
 * (16 numbers each, row-major) with the free joint's value `free_value` (a 7-joint arm's; 0 for a 6-joint
 * one); q (rows x IK_SOLUTIONS x IK_NQ) and ok (rows x IK_SOLUTIONS) get the last pass's solutions,
 * counts (rows) their numbers. */
double ik_all_ns(const double *p, const double *T, double free_value, int rows, int reps, double *q, int *ok, int *counts)
{
    double *times = malloc(sizeof(double) * (size_t)reps), median;
    int r, i;
    for (r = 0; r < reps; ++r) {
        const double t0 = now_ns();
        for (i = 0; i < rows; ++i) {
            counts[i] = IK_ALL(p, T + 16 * i, free_value, q + (size_t)i * IK_SOLUTIONS * IK_NQ, ok + (size_t)i * IK_SOLUTIONS);
        }
        times[r] = (now_ns() - t0) / rows;
    }
    qsort(times, (size_t)reps, sizeof(double), ascending);
    median = times[reps / 2];
    free(times);
    return median;
}
