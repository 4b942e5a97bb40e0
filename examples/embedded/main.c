/*
 * An embedded-style host of libnpgpe: a fixed-period loop (absolute-time
 * sleeps on CLOCK_MONOTONIC) that tunes a controller's gains with one
 * ask/tell per period, checkpoints every k iterations into static storage,
 * and survives a simulated reset: the optimizer is dropped and restored from
 * the newest checkpoint, and the periods since then are run again.
 * After tuner_init nothing is allocated until the reset; tuner_restore
 * allocates the new handle, as a boot would.
 *
 *   embedded_loop [periods [period_us [reset_at [k]]]]
 *       defaults: 3000 periods of 1000 us, reset at period 1700, k = 5
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tuner.h"

static tuner_storage storage; /* retained across the reset */

static long long ns(const struct timespec *t) { return t->tv_sec * 1000000000LL + t->tv_nsec; }

static void advance(struct timespec *t, long period_ns)
{
    t->tv_nsec += period_ns;
    while (t->tv_nsec >= 1000000000L) {
        t->tv_nsec -= 1000000000L;
        ++t->tv_sec;
    }
}

int main(int argc, char **argv)
{
    const long periods = argc > 1 ? atol(argv[1]) : 3000;
    const long period_ns = 1000L * (argc > 2 ? atol(argv[2]) : 1000);
    const long reset_at = argc > 3 ? atol(argv[3]) : 1700;
    const size_t k = argc > 4 ? (size_t)atol(argv[4]) : 5;
    tuner t;
    npgpe_status s = tuner_init(&t, &storage, k ? k : 1, 1);
    if (s != NPGPE_OK) {
        fprintf(stderr, "tuner_init: %s\n", npgpe_status_string(s));
        return 1;
    }
    printf("checkpoint: %zu bytes per slot (of %d), every %zu iterations\n", t.checkpoint_size,
           TUNER_CHECKPOINT_CAP, t.checkpoint_every);

    struct timespec next, begin, end;
    long long worst_ns = 0;
    long overruns = 0;
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (long p = 0; p < periods; ++p) {
        advance(&next, period_ns);
        if (p == reset_at) {
            const size_t before = npgpe_iteration(t.h);
            if ((s = tuner_restore(&t)) != NPGPE_OK) {
                fprintf(stderr, "reset at period %ld: no valid checkpoint\n", p);
                return 1;
            }
            printf("reset at period %ld, iteration %zu: restored iteration %zu\n", p, before,
                   npgpe_iteration(t.h));
        } else {
            clock_gettime(CLOCK_MONOTONIC, &begin);
            s = tuner_period(&t, NULL);
            clock_gettime(CLOCK_MONOTONIC, &end);
            if (s != NPGPE_OK) {
                fprintf(stderr, "period %ld: %s: %s\n", p, npgpe_status_string(s), npgpe_last_error(t.h));
                tuner_destroy(&t);
                return 1;
            }
            const long long work = ns(&end) - ns(&begin);
            worst_ns = work > worst_ns ? work : worst_ns;
            overruns += ns(&end) > ns(&next);
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    }
    double mu[TUNER_DIM];
    npgpe_get_mean(t.h, mu);
    printf("after %ld periods: iteration %zu, gains kp = %.4f, kd = %.4f, return %.6f\n", periods,
           npgpe_iteration(t.h), mu[0], mu[1], tuner_episode_return(mu));
    printf("worst period's work %.1f us of %ld us; %ld periods ended late (wake-up latency included)\n", worst_ns / 1e3, period_ns / 1000,
           overruns);
    tuner_destroy(&t);
    return 0;
}
