/* One quadrotor handle per thread: handles share nothing, so flights run in
 * parallel give bit for bit the returns of the same flights run one after
 * another (the experiments evaluate a batch this way). */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include "npgpe.h"

enum { THREADS = 2, FLIGHTS = 6 };

static const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};

/* Gains of flight k, all distinct and near rho0. */
static void gains_of(int k, double g[6])
{
    memcpy(g, rho0, sizeof rho0);
    g[k % 6] += 0.01 * (k + 1);
}

typedef struct {
    int first; /* flights first, first + THREADS, ... */
    double ret[FLIGHTS];
    npgpe_status status;
} job;

static void *run(void *arg)
{
    job *j = arg;
    npgpe_quadrotor *q = NULL;
    j->status = npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L2_SQUARED);
    for (int k = j->first; k < FLIGHTS && j->status == NPGPE_OK; k += THREADS) {
        double g[6];
        gains_of(k, g);
        j->status = npgpe_quadrotor_return(q, g, &j->ret[k]);
    }
    npgpe_quadrotor_destroy(q);
    return NULL;
}

static void parallel_flights_equal_sequential_ones(void **state)
{
    (void)state;
    double sequential[FLIGHTS];
    npgpe_quadrotor *q = NULL;
    assert_int_equal(npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L2_SQUARED), NPGPE_OK);
    for (int k = 0; k < FLIGHTS; ++k) {
        double g[6];
        gains_of(k, g);
        assert_int_equal(npgpe_quadrotor_return(q, g, &sequential[k]), NPGPE_OK);
    }
    npgpe_quadrotor_destroy(q);

    pthread_t th[THREADS];
    job jobs[THREADS];
    for (int i = 0; i < THREADS; ++i) {
        jobs[i].first = i;
        assert_int_equal(pthread_create(&th[i], NULL, run, &jobs[i]), 0);
    }
    for (int i = 0; i < THREADS; ++i)
        assert_int_equal(pthread_join(th[i], NULL), 0);
    for (int k = 0; k < FLIGHTS; ++k) {
        assert_int_equal(jobs[k % THREADS].status, NPGPE_OK);
        assert_memory_equal(&jobs[k % THREADS].ret[k], &sequential[k], sizeof(double));
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(parallel_flights_equal_sequential_ones),
)
