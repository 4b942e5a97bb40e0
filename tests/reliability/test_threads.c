/* Distinct handles used from distinct threads at once are safe: every thread
 * drives its own handle (each method, with checkpoints saved and loaded on
 * the way) and gets exactly the trajectory that the same run gives alone.
 * Built with -fsanitize=thread by tests/sanitize/run.sh, where ThreadSanitizer
 * reports any data race between them. One handle must not be shared without
 * a lock (npgpe.h); nothing here shares one. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <pthread.h>

#include <cmocka.h>
#include "../test_main.h"

#include <npgpe.h>

#define THREADS 6
#define D 3
#define BATCH 12
#define ITERATIONS 60

typedef struct {
    int index;
    double mu[D];
    uint64_t last_id;
    int failures;
} job;

static double value(const double *t)
{
    const double q = (t[0] - 1) * (t[0] - 1) + 2 * t[1] * t[1] + 0.5 * (t[2] + 1) * (t[2] + 1);
    return 3.0 - q / (1.0 + q / 50.0);
}

static void *run(void *arg)
{
    job *j = arg;
    const npgpe_method m = (npgpe_method)(j->index % 3);
    const double mean0[D] = {0.0, 0.5, 0.0}, sigma[D] = {0.2, 0.2, 0.2};
    npgpe *h = NULL;
    if (npgpe_create(&h, m, D, mean0, sigma, BATCH, 1000u + (uint64_t)j->index) != NPGPE_OK)
        return (void *)1;
    if (m != NPGPE_NEWTON)
        npgpe_set_step_size(h, m == NPGPE_PGPE ? 0.05 : 0.5);
    npgpe_set_antithetic(h, j->index / 3 % 2);
    unsigned char blob[1 << 14];
    for (int it = 0; it < ITERATIONS; ++it) {
        double theta[D];
        uint64_t id;
        for (int k = 0; k < BATCH; ++k) {
            if (npgpe_sample(h, theta, &id) != NPGPE_OK ||
                npgpe_report_return(h, id, value(theta)) != NPGPE_OK)
                ++j->failures;
            j->last_id = id;
        }
        if (npgpe_step(h) != NPGPE_OK)
            npgpe_discard_batch(h);
        if (it % 10 == 5) { /* through a checkpoint */
            size_t n = 0;
            npgpe *g = NULL;
            if (npgpe_save(h, blob, sizeof blob, &n) != NPGPE_OK || npgpe_load(&g, blob, n) != NPGPE_OK)
                ++j->failures;
            npgpe_destroy(h);
            h = g;
        }
        (void)npgpe_last_error(h);
        (void)npgpe_status_string(NPGPE_EINVAL);
    }
    npgpe_get_mean(h, j->mu);
    npgpe_destroy(h);
    return NULL;
}

static void test_distinct_handles_in_distinct_threads_match_the_lone_runs(void **state)
{
    (void)state;
    job alone[THREADS], together[THREADS];
    for (int i = 0; i < THREADS; ++i) {
        memset(&alone[i], 0, sizeof alone[i]);
        alone[i].index = i;
        assert_null(run(&alone[i]));
        assert_int_equal(alone[i].failures, 0);
    }
    for (int round = 0; round < 3; ++round) {
        pthread_t t[THREADS];
        for (int i = 0; i < THREADS; ++i) {
            memset(&together[i], 0, sizeof together[i]);
            together[i].index = i;
            assert_int_equal(pthread_create(&t[i], NULL, run, &together[i]), 0);
        }
        for (int i = 0; i < THREADS; ++i) {
            void *r = NULL;
            assert_int_equal(pthread_join(t[i], &r), 0);
            assert_null(r);
            assert_int_equal(together[i].failures, 0);
            assert_memory_equal(together[i].mu, alone[i].mu, sizeof alone[i].mu);
            assert_int_equal(together[i].last_id, alone[i].last_id);
        }
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_distinct_handles_in_distinct_threads_match_the_lone_runs),
)
