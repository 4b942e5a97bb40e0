/* A step divided over calls (npgpe_set_step_work) is the undivided step:
 * the same samples and means bit for bit, for the regression estimator with
 * and without sample reuse and under each step control; it takes more calls
 * (one piece of work per call under a budget of one multiply-add, and the
 * Householder reduction alone has p - 1 pieces); a checkpoint taken between
 * the calls of a step resumes it; and the divided loop allocates nothing
 * (the counter of tests/reliability). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "alloc_counter.h"
#include "helpers.h"

#define DMAX 5
#define EVALS 1500

/* The quadratic of helpers.h, exact or with a noise of sd ~0.006 that is a
 * function of theta's bits, so that two handles asking the same theta get
 * the same return. */
static double noisy(const void *ctx, const double *theta)
{
    const quadratic *q = ctx;
    uint64_t h = 0x9e3779b97f4a7c15u;
    for (size_t i = 0; i < q->dim; ++i) {
        uint64_t bits;
        memcpy(&bits, &theta[i], sizeof bits);
        h = (h ^ bits) * 0xbf58476d1ce4e5b9u;
        h ^= h >> 31;
    }
    return quadratic_value(q, theta) + 0.02 * ((double)(h >> 11) / 9007199254740992.0 - 0.5);
}


typedef struct {
    int recommended; /* npgpe_create_recommended, else the fit without reuse */
    npgpe_step_control control;
    size_t dim;
    int exact; /* no noise: the recommended handle's first fits interpolate fewer than p samples */
} config;

static const config *current; /* whose objective drive() evaluates */

static double return_of(const quadratic *q, const double *theta)
{
    return current->exact ? quadratic_value(q, theta) : noisy(q, theta);
}

static npgpe *make(const config *c, size_t work)
{
    current = c;
    const double mu0[DMAX] = {0.4, -0.3, 0.2, 0.1, -0.2}, sigma[DMAX] = {0.3, 0.3, 0.3, 0.3, 0.3};
    npgpe *h = NULL;
    if (c->recommended) {
        assert_int_equal(npgpe_create_recommended(&h, c->dim, mu0, sigma, 5), NPGPE_OK);
    } else {
        const size_t p = (c->dim + 1) * (c->dim + 2) / 2;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, c->dim, mu0, sigma, 2 * p, 5), NPGPE_OK);
        assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, c->control), NPGPE_OK);
    }
    assert_int_equal(npgpe_set_step_work(h, work), NPGPE_OK);
    return h;
}

/* The loop of a host that steps whenever no ask is left, for `evals`
 * returns; thetas (if not NULL) receives every theta asked. Returns the
 * npgpe_step calls made. With stop_mid_step, returns early (evals then
 * holds the returns told) right after a call that left a step unfinished. */
static size_t drive(npgpe *h, const quadratic *q, size_t *evals, double *thetas, int stop_mid_step)
{
    size_t calls = 0, n = 0;
    while (n < *evals) {
        if (npgpe_asks_left(h) == 0) {
            const size_t it = npgpe_iteration(h);
            assert_int_equal(npgpe_step(h), NPGPE_OK);
            ++calls;
            if (stop_mid_step && npgpe_asks_left(h) == 0 && npgpe_iteration(h) == it) {
                *evals = n;
                return calls;
            }
            continue;
        }
        double theta[DMAX];
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        if (thetas)
            memcpy(thetas + n * q->dim, theta, q->dim * sizeof *theta);
        assert_int_equal(npgpe_report_return(h, id, return_of(q, theta)), NPGPE_OK);
        ++n;
    }
    return calls;
}

static const config configs[] = {
    {0, NPGPE_STEP_UNIT, 3, 0},
    {0, NPGPE_STEP_LINE_SEARCH, 3, 0},
    {0, NPGPE_STEP_TRUST_REGION, 2, 0},
    {1, NPGPE_STEP_LINE_SEARCH, 4, 0},
    {1, NPGPE_STEP_LINE_SEARCH, 5, 1},
};
#define CONFIGS (sizeof configs / sizeof *configs)

static void test_a_divided_step_is_the_undivided_step(void **state)
{
    (void)state;
    for (size_t k = 0; k < CONFIGS; ++k) {
        const config *c = &configs[k];
        const quadratic q = quadratic_make(c->dim);
        const size_t p = (c->dim + 1) * (c->dim + 2) / 2;
        double *whole = malloc(EVALS * DMAX * sizeof *whole), *part = malloc(EVALS * DMAX * sizeof *part);
        size_t evals = EVALS;
        npgpe *a = make(c, 0);
        const size_t calls_whole = drive(a, &q, &evals, whole, 0);
        const size_t iterations = npgpe_iteration(a);
        assert_true(iterations > 3);
        const size_t works[] = {1, 30, 1000000};
        for (size_t w = 0; w < 3; ++w) {
            const size_t work = works[w];
            npgpe *b = make(c, work);
            evals = EVALS;
            const size_t calls = drive(b, &q, &evals, part, 0);
            assert_memory_equal(part, whole, EVALS * c->dim * sizeof *whole);
            assert_same_mean(a, b);
            assert_int_equal(npgpe_iteration(b), iterations);
            print_message("config %zu, %zu multiply-adds per call: %zu step calls, undivided %zu\n", k, work,
                          calls, calls_whole);
            /* At one multiply-add a call, each fit takes a call per piece:
             * p - 1 Householder columns at least. */
            if (work == 1)
                assert_true(calls >= calls_whole + iterations * (p - 1));
            else if (work == 30)
                assert_true(calls > calls_whole);
            else /* more than a whole fit of these p costs */
                assert_int_equal(calls, calls_whole);
            npgpe_destroy(b);
        }
        npgpe_destroy(a);
        free(whole);
        free(part);
    }
}

static void test_a_checkpoint_between_the_calls_of_a_step_resumes_it(void **state)
{
    (void)state;
    for (size_t k = 0; k < CONFIGS; ++k) {
        const config *c = &configs[k];
        const quadratic q = quadratic_make(c->dim);
        npgpe *b = make(c, 50);
        size_t evals = EVALS / 2;
        /* Past the first fits, to the first call that leaves a step unfinished. */
        drive(b, &q, &evals, NULL, 0);
        evals = EVALS;
        drive(b, &q, &evals, NULL, 1);
        assert_true(evals < EVALS);
        assert_int_equal(npgpe_asks_left(b), 0);
        size_t len = 0;
        assert_int_equal(npgpe_save(b, NULL, 0, &len), NPGPE_OK);
        unsigned char *blob = malloc(len);
        assert_int_equal(npgpe_save(b, blob, len, &len), NPGPE_OK);
        npgpe *r = NULL;
        assert_int_equal(npgpe_load(&r, blob, len), NPGPE_OK);
        double v = 0;
        assert_int_equal(npgpe_get_option(r, NPGPE_OPTION_STEP_WORK, &v), NPGPE_OK);
        assert_true(v == 50);
        double *th_b = malloc(EVALS * DMAX * sizeof *th_b), *th_r = malloc(EVALS * DMAX * sizeof *th_r);
        size_t more_b = EVALS / 2, more_r = EVALS / 2;
        drive(b, &q, &more_b, th_b, 0);
        drive(r, &q, &more_r, th_r, 0);
        assert_memory_equal(th_b, th_r, EVALS / 2 * c->dim * sizeof *th_b);
        assert_same_mean(b, r);
        assert_int_equal(npgpe_iteration(b), npgpe_iteration(r));
        npgpe_destroy(b);
        npgpe_destroy(r);
        free(blob);
        free(th_b);
        free(th_r);
    }
}

static void test_the_divided_loop_allocates_nothing(void **state)
{
    (void)state;
    alloc_counter_start();
    npgpe *probe = make(&configs[0], 0);
    const int counting = alloc_counter_works() && alloc_counter_stop().allocations > 0;
    npgpe_destroy(probe);
    if (!counting)
        skip();
    for (size_t k = 0; k < CONFIGS; ++k) {
        const quadratic q = quadratic_make(configs[k].dim);
        npgpe *h = make(&configs[k], 20);
        size_t evals = EVALS;
        alloc_counter_start();
        drive(h, &q, &evals, NULL, 0);
        const alloc_counts n = alloc_counter_stop();
        if (n.allocations != 0)
            fail_msg("config %zu: %lu allocations in the loop", k, n.allocations);
        npgpe_destroy(h);
    }
}

static void test_step_work_is_refused_out_of_range_and_for_other_methods(void **state)
{
    (void)state;
    const double mu0[1] = {0.0}, sigma[1] = {1.0};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 1, mu0, sigma, 4, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_step_work(h, 100), NPGPE_ESTATE);
    npgpe_destroy(h);
    h = make(&configs[0], 0);
    assert_int_equal(npgpe_set_step_work(h, ((size_t)1 << 30) + 1), NPGPE_EINVAL);
    double v = -1;
    assert_int_equal(npgpe_get_option(h, NPGPE_OPTION_STEP_WORK, &v), NPGPE_OK);
    assert_true(v == 0);
    assert_int_equal(npgpe_set_step_work(NULL, 1), NPGPE_EINVAL);
    npgpe_destroy(h);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_a_divided_step_is_the_undivided_step),
    cmocka_unit_test(test_a_checkpoint_between_the_calls_of_a_step_resumes_it),
    cmocka_unit_test(test_the_divided_loop_allocates_nothing),
    cmocka_unit_test(test_step_work_is_refused_out_of_range_and_for_other_methods))
