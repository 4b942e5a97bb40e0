/* Times the bundled models: one 40 s quadrotor flight with rho0 (the unit of
 * the paper's quadrotor experiment) and one 30-step scalar LQR episode.
 * A benchmark, not a test: `meson compile -C build bench_models && build/tests/bench/bench_models [flights]`. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "npgpe.h"

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now(void) { return clock_s(CLOCK_MONOTONIC); }

/* CPU time of this process: what a flight costs when other work shares the cores. */
static double cpu(void) { return clock_s(CLOCK_PROCESS_CPUTIME_ID); }

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    const int flights = argc > 1 ? atoi(argv[1]) : 200;
    if (flights < 1) {
        fprintf(stderr, "usage: %s [flights >= 1]\n", argv[0]);
        return 2;
    }
    const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};
    npgpe_quadrotor *q = NULL;
    if (npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L1) != NPGPE_OK)
        return 1;
    double *t = malloc((size_t)flights * sizeof *t), ret = 0.0;
    volatile double sink = 0.0; /* keeps the timed calls from being optimized away */
    if (!t)
        return 1;
    (void)npgpe_quadrotor_return(q, rho0, &ret); /* warm-up */
    const double cpu0 = cpu();
    for (int i = 0; i < flights; ++i) {
        const double t0 = now();
        npgpe_quadrotor_return(q, rho0, &ret);
        t[i] = now() - t0;
        sink += ret;
    }
    const double cpu_per_flight = (cpu() - cpu0) / flights;
    qsort(t, (size_t)flights, sizeof *t, compare);
    double mean = 0.0;
    for (int i = 0; i < flights; ++i)
        mean += t[i] / flights;
    printf("quadrotor: one 40 s flight (4000 control steps, rk8pd), %d flights: "
           "wall median %.1f us, min %.1f us, mean %.1f us; CPU %.1f us  (d1 return %.4f)\n",
           flights, 1e6 * t[flights / 2], 1e6 * t[0], 1e6 * mean, 1e6 * cpu_per_flight, ret);
    npgpe_quadrotor_destroy(q);

    const double one = 1.0, x0 = 10.0, theta = -0.5;
    npgpe_lqr *lqr = NULL;
    if (npgpe_lqr_create(&lqr, 1, 1, &one, &one, &one, &one, &x0, 0.95, 30) != NPGPE_OK)
        return 1;
    const int episodes = 200000;
    double t0 = now();
    for (int i = 0; i < episodes; ++i) {
        npgpe_lqr_return(lqr, &theta, &ret);
        sink += ret;
    }
    const double roll = (now() - t0) / episodes;
    t0 = now();
    for (int i = 0; i < episodes; ++i) {
        npgpe_lqr_closed_form_return(lqr, &theta, &ret);
        sink += ret;
    }
    const double closed = (now() - t0) / episodes;
    printf("scalar LQR: one 30-step episode: rollout %.3f us, closed form %.3f us (%d each)\n",
           1e6 * roll, 1e6 * closed, episodes);
    npgpe_lqr_destroy(lqr);
    free(t);
    return 0;
}
