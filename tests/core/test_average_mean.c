/* npgpe_get_average_mean: the average of the means over the last fifth of the
 * budget, or without one from a grid point of the returns told, where it
 * lies within one sigma of the mean. The truths are the
 * means the test reads itself after each iteration (npgpe_get_mean) and
 * averages on its own; and, under noise, the optimum theta* of the
 * quadratic, which the average must come nearer than the last mean
 * (iterate averaging). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

#define DIM 2
#define MAX_ITERATIONS 4000

static npgpe *recommended(uint64_t seed)
{
    const double mu0[DIM] = {1.0, 1.0}, sigma[DIM] = {0.5, 0.5};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, DIM, mu0, sigma, seed), NPGPE_OK);
    return h;
}

/* The means at the end of each iteration and the returns told by then. */
typedef struct {
    double mean[MAX_ITERATIONS][DIM];
    uint64_t told[MAX_ITERATIONS];
    size_t n;
} trace;

/* Runs phases until the budget stops the run (a batch the budget cut short
 * cannot be stepped); records each iteration's mean, and checks that the
 * average is the mean until the window begins. */
static void run_to_budget(npgpe *h, objective f, const void *ctx, trace *t, uint64_t window_start)
{
    t->n = 0;
    while (npgpe_should_stop(h) != NPGPE_STOP_MAX_EVALUATIONS) {
        const size_t it = npgpe_iteration(h);
        if (run_phase(h, f, ctx, NULL) != NPGPE_OK)
            break;
        if (npgpe_iteration(h) == it)
            continue;
        assert_true(t->n < MAX_ITERATIONS);
        assert_int_equal(npgpe_get_mean(h, t->mean[t->n]), NPGPE_OK);
        t->told[t->n] = npgpe_evaluations(h);
        if (t->told[t->n] < window_start) {
            double average[DIM];
            assert_int_equal(npgpe_get_average_mean(h, average), NPGPE_OK);
            assert_memory_equal(average, t->mean[t->n], sizeof average);
        }
        ++t->n;
    }
}

/* |a - m ./ sigma| / sqrt(DIM): a's distance from m in units of sigma. */
static double sigma_distance(const double *a, const double *m, const double *sigma)
{
    double s = 0.0;
    for (size_t i = 0; i < DIM; ++i)
        s += ((a[i] - m[i]) / sigma[i]) * ((a[i] - m[i]) / sigma[i]);
    return sqrt(s / DIM);
}

/* The average of the recorded means told at or after `from`; their count. */
static size_t average_from(const trace *t, uint64_t from, double *out)
{
    size_t count = 0;
    memset(out, 0, DIM * sizeof(double));
    for (size_t k = 0; k < t->n; ++k)
        if (t->told[k] >= from) {
            for (size_t i = 0; i < DIM; ++i)
                out[i] += t->mean[k][i];
            ++count;
        }
    for (size_t i = 0; i < DIM; ++i)
        out[i] /= (double)count;
    return count;
}

static void test_the_average_is_that_of_the_means_of_the_last_fifth(void **state)
{
    (void)state;
    static trace t;
    const uint64_t budget = 2000, start = budget - budget / 5; /* 1600 */
    const quadratic q = quadratic_make(DIM);
    noisy_quadratic f = noisy_make(&q, 7, 0.05);
    npgpe *h = recommended(11);
    assert_int_equal(npgpe_set_max_evaluations(h, budget), NPGPE_OK);
    run_to_budget(h, noisy_objective, &f, &t, start);
    double want[DIM], got[DIM], sigma[DIM];
    const size_t count = average_from(&t, start, want);
    assert_true(count >= 2);
    assert_true(count < t.n);
    assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
    assert_true(sigma_distance(want, t.mean[t.n - 1], sigma) <= 1.0); /* within reach: the average is written */
    assert_int_equal(npgpe_get_average_mean(h, got), NPGPE_OK);
    for (size_t i = 0; i < DIM; ++i) /* a running mean against a sum: rounding alone */
        assert_true(fabs(got[i] - want[i]) <= 1e-13 * (1.0 + fabs(want[i])));

    /* A new budget is a new window: none averaged yet. */
    assert_int_equal(npgpe_set_max_evaluations(h, 2 * budget), NPGPE_OK);
    double mean[DIM];
    assert_int_equal(npgpe_get_mean(h, mean), NPGPE_OK);
    assert_int_equal(npgpe_get_average_mean(h, got), NPGPE_OK);
    assert_memory_equal(got, mean, sizeof mean);
    assert_int_equal(npgpe_get_average_mean(h, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_average_mean(NULL, got), NPGPE_EINVAL);
    npgpe_destroy(h);
    noisy_free(&f);
}

/* -sum_i sqrt(1 + theta_i^2): far from 0 nearly linear, so that the Newton
 * steps are cut to the radius the samples describe and the mean descends by
 * a bounded length per iteration. */
static double hyperbolic(const void *ctx, const double *theta)
{
    (void)ctx;
    double s = 0.0;
    for (size_t i = 0; i < DIM; ++i)
        s += sqrt(1.0 + theta[i] * theta[i]);
    return -s;
}

/* Exact returns from far away: the means of the window are a descent, many
 * sigma long, and their average lags behind it by more than one sigma; the
 * last mean is written. */
static void test_an_average_beyond_one_sigma_gives_the_mean(void **state)
{
    (void)state;
    static trace t;
    const uint64_t budget = 100;
    const double mu0[DIM] = {30.0, -30.0}, sigma0[DIM] = {0.01, 0.01};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, DIM, mu0, sigma0, 3), NPGPE_OK);
    assert_int_equal(npgpe_set_max_evaluations(h, budget), NPGPE_OK);
    run_to_budget(h, hyperbolic, NULL, &t, budget - budget / 5);
    double average[DIM], sigma[DIM], got[DIM];
    assert_true(average_from(&t, budget - budget / 5, average) >= 2);
    assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
    print_message("the average is %g sigma from the mean\n", sigma_distance(average, t.mean[t.n - 1], sigma));
    assert_true(sigma_distance(average, t.mean[t.n - 1], sigma) > 1.0);
    assert_int_equal(npgpe_get_average_mean(h, got), NPGPE_OK);
    assert_memory_equal(got, t.mean[t.n - 1], sizeof got);
    npgpe_destroy(h);
}

/* Without a budget the window starts at the largest point of the grid
 * 4, 5, 6, 7, 8, 10, ... (each the one before plus its quarter, rounded
 * down) at or below T - T / 5, T the returns told: after every iteration
 * of a run of `evaluations` returns of f the average is that of the means
 * of the iterations completed once the returns told reached that point,
 * computed here from the recorded means, or the mean where that average
 * lies beyond one sigma or no grid point is low enough yet. Records the
 * run in t; returns the iterations that wrote an average of two means or
 * more. */
static size_t expect_grid_windows(objective f, const void *ctx, uint64_t seed, uint64_t evaluations, trace *t)
{
    npgpe *h = recommended(seed);
    size_t averaged = 0;
    t->n = 0;
    while (npgpe_evaluations(h) < evaluations) {
        const size_t it = npgpe_iteration(h);
        assert_int_equal(run_phase(h, f, ctx, NULL), NPGPE_OK);
        if (npgpe_iteration(h) == it)
            continue;
        assert_true(t->n < MAX_ITERATIONS);
        double *mean = t->mean[t->n];
        assert_int_equal(npgpe_get_mean(h, mean), NPGPE_OK);
        const uint64_t told = t->told[t->n++] = npgpe_evaluations(h);
        uint64_t start = 0;
        for (uint64_t g = 4; g <= told - told / 5; g += g / 4)
            start = g;
        double want[DIM], got[DIM], sigma[DIM];
        memcpy(want, mean, sizeof want);
        assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
        if (start > 0) {
            double average[DIM];
            const size_t count = average_from(t, start, average);
            assert_true(count >= 1);
            const double distance = sigma_distance(average, mean, sigma);
            if (fabs(distance - 1.0) < 1e-9)
                continue; /* at the reach, rounding decides */
            if (distance < 1.0) {
                memcpy(want, average, sizeof want);
                averaged += count >= 2;
            }
        }
        assert_int_equal(npgpe_get_average_mean(h, got), NPGPE_OK);
        for (size_t i = 0; i < DIM; ++i) /* a running mean against a sum: rounding alone */
            assert_true(fabs(got[i] - want[i]) <= 1e-13 * (1.0 + fabs(want[i])));
    }
    npgpe_destroy(h);
    return averaged;
}

/* Under noise (iterations of about a hundred returns) and on exact returns
 * (a few returns each: over 3000 returns 32 windows start in the three
 * slots, each giving way to the next). */
static void test_without_a_budget_it_averages_from_a_grid_point(void **state)
{
    (void)state;
    static trace t;
    const quadratic q = quadratic_make(DIM);
    noisy_quadratic f = noisy_make(&q, 3, 0.05);
    size_t averaged = expect_grid_windows(noisy_objective, &f, 5, 3000, &t);
    print_message("noisy: %zu of %zu iterations wrote an average\n", averaged, t.n);
    assert_true(averaged >= t.n / 2);
    noisy_free(&f);
    averaged = expect_grid_windows(quadratic_objective, &q, 7, 3000, &t);
    print_message("exact: %zu of %zu iterations wrote an average\n", averaged, t.n);
    assert_true(t.n >= 300);
}

/* Runs h until it has told `until` returns or, with a budget, until the
 * budget stops it; records its iterations as run_to_budget does. */
static void run_until(npgpe *h, objective f, const void *ctx, trace *t, uint64_t until)
{
    uint64_t budget = 0;
    assert_int_equal(npgpe_get_max_evaluations(h, &budget), NPGPE_OK);
    if (budget > 0) {
        run_to_budget(h, f, ctx, t, 0);
        return;
    }
    t->n = 0;
    while (npgpe_evaluations(h) < until) {
        const size_t it = npgpe_iteration(h);
        assert_int_equal(run_phase(h, f, ctx, NULL), NPGPE_OK);
        if (npgpe_iteration(h) != it)
            ++t->n;
    }
}

/* Saved inside the window (with a budget of 3000, or without one) and
 * loaded, the handle ends with the same average, to the bit, as the one
 * that went on. */
static void expect_resumed_average(uint64_t budget)
{
    const uint64_t end = 3000;
    const quadratic q = quadratic_make(DIM);
    noisy_quadratic f = noisy_make(&q, 17, 0.05);
    npgpe *h = recommended(23);
    if (budget > 0)
        assert_int_equal(npgpe_set_max_evaluations(h, budget), NPGPE_OK);
    while (npgpe_evaluations(h) < end - end / 10) /* inside the window, maybe mid-iteration */
        assert_int_equal(run_phase(h, noisy_objective, &f, NULL), NPGPE_OK);
    size_t len = 0;
    assert_int_equal(npgpe_save(h, NULL, 0, &len), NPGPE_OK);
    unsigned char *blob = malloc(len);
    assert_non_null(blob);
    assert_int_equal(npgpe_save(h, blob, len, NULL), NPGPE_OK);
    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, blob, len), NPGPE_OK);
    noisy_quadratic f2 = noisy_make(&q, 1, 0.05);
    gsl_rng_memcpy(f2.rng, f.rng);
    static trace t1, t2;
    run_until(h, noisy_objective, &f, &t1, end);
    run_until(g, noisy_objective, &f2, &t2, end);
    assert_int_equal(t1.n, t2.n);
    double a[DIM], b[DIM], mean[DIM];
    assert_int_equal(npgpe_get_average_mean(h, a), NPGPE_OK);
    assert_int_equal(npgpe_get_average_mean(g, b), NPGPE_OK);
    assert_memory_equal(a, b, sizeof a);
    assert_int_equal(npgpe_get_mean(h, mean), NPGPE_OK);
    print_message("budget %lu: average %g %g, mean %g %g\n", (unsigned long)budget, a[0], a[1], mean[0], mean[1]);
    assert_memory_not_equal(a, mean, sizeof a); /* the window held means other than the last */
    free(blob);
    npgpe_destroy(g);
    npgpe_destroy(h);
    noisy_free(&f);
    noisy_free(&f2);
}

static void test_the_average_resumes_from_a_checkpoint(void **state)
{
    (void)state;
    expect_resumed_average(3000);
    expect_resumed_average(0);
}

/* (x - theta*)^T M (x - theta*) / 2: the true error of a returned point. */
static double error_of(const quadratic *q, const double *x)
{
    return q->c - quadratic_value(q, x);
}

static int by_value(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Under noise of sd 1 % of the initial error, over 9 seeds, the median true
 * error of the average is below that of the last mean. (The benchmark,
 * tests/bench/bench_peers.py, measured 1/6 on the 2-d sphere over 15 seeds;
 * the test asserts only the direction.) */
static void test_the_average_lands_nearer_the_optimum_under_noise(void **state)
{
    (void)state;
    enum { SEEDS = 9 };
    const uint64_t budget = 3000;
    double e_mean[SEEDS], e_average[SEEDS];
    size_t it = 0;
    for (int s = 0; s < SEEDS; ++s) {
        const quadratic q = quadratic_make(DIM);
        const double x0[DIM] = {1.0, 1.0};
        noisy_quadratic f = noisy_make(&q, 100 + (unsigned long)s, 0.01 * error_of(&q, x0));
        npgpe *h = recommended(1000 + (uint64_t)s);
        assert_int_equal(npgpe_set_max_evaluations(h, budget), NPGPE_OK);
        static trace t;
        run_to_budget(h, noisy_objective, &f, &t, budget - budget / 5);
        it = t.n;
        assert_int_equal(npgpe_evaluations(h), budget);
        double mean[DIM], average[DIM];
        assert_int_equal(npgpe_get_mean(h, mean), NPGPE_OK);
        assert_int_equal(npgpe_get_average_mean(h, average), NPGPE_OK);
        e_mean[s] = error_of(&q, mean);
        e_average[s] = error_of(&q, average);
        npgpe_destroy(h);
        noisy_free(&f);
    }
    qsort(e_mean, SEEDS, sizeof(double), by_value);
    qsort(e_average, SEEDS, sizeof(double), by_value);
    print_message("median true error: last mean %g, average %g (%zu iterations in the last run)\n", e_mean[SEEDS / 2], e_average[SEEDS / 2], it);
    assert_true(e_average[SEEDS / 2] < e_mean[SEEDS / 2]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_the_average_is_that_of_the_means_of_the_last_fifth),
        cmocka_unit_test(test_an_average_beyond_one_sigma_gives_the_mean),
        cmocka_unit_test(test_without_a_budget_it_averages_from_a_grid_point),
        cmocka_unit_test(test_the_average_resumes_from_a_checkpoint),
        cmocka_unit_test(test_the_average_lands_nearer_the_optimum_under_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
