/* Stop criteria, best so far and the whole loop (npgpe_optimize): every stop
 * reason, a budget hit mid-batch and mid-line-search, and a failing objective
 * that loses nothing. The truths are counts and returns the test keeps itself. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

static npgpe *make(npgpe_method m, size_t dim, size_t batch, uint64_t seed)
{
    const double mu0[MAX_DIM] = {0.4, -0.3, 0.2, 0.1, 0.0, -0.1};
    const double sigma[MAX_DIM] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, m, dim, mu0, sigma, batch, seed), NPGPE_OK);
    return h;
}

/* Asks one sample, tells f of it; returns the return. */
static double ask_tell(npgpe *h, const quadratic *q, double *theta)
{
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    const double r = quadratic_value(q, theta);
    assert_int_equal(npgpe_report_return(h, id, r), NPGPE_OK);
    return r;
}

static void test_defaults_getters_and_domains(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_NEWTON, 2, 10, 1);
    uint64_t n = 7;
    double t = 0, x = 1;
    size_t p = 0;
    assert_int_equal(npgpe_get_max_evaluations(h, &n), NPGPE_OK);
    assert_int_equal(npgpe_get_target_return(h, &t), NPGPE_OK);
    assert_int_equal(npgpe_get_xtol(h, &x), NPGPE_OK);
    assert_int_equal(npgpe_get_no_progress_iterations(h, &p), NPGPE_OK);
    assert_true(n == 0 && t == INFINITY && x == 0.0 && p == 20);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    assert_int_equal(npgpe_evaluations(h), 0);

    assert_int_equal(npgpe_set_max_evaluations(h, 123), NPGPE_OK);
    assert_int_equal(npgpe_set_target_return(h, -4.5), NPGPE_OK);
    assert_int_equal(npgpe_set_xtol(h, 1e-3), NPGPE_OK);
    assert_int_equal(npgpe_set_no_progress_iterations(h, 7), NPGPE_OK);
    const double bad_target[] = {NAN, -INFINITY}, bad_xtol[] = {NAN, -1e-9, INFINITY};
    for (size_t k = 0; k < 2; ++k) {
        assert_int_equal(npgpe_set_target_return(h, bad_target[k]), NPGPE_EINVAL);
        assert_non_null(strstr(npgpe_last_error(h), "target"));
    }
    for (size_t k = 0; k < 3; ++k) {
        assert_int_equal(npgpe_set_xtol(h, bad_xtol[k]), NPGPE_EINVAL);
        assert_non_null(strstr(npgpe_last_error(h), "xtol"));
    }
    /* The refusals changed nothing. */
    npgpe_get_max_evaluations(h, &n);
    npgpe_get_target_return(h, &t);
    npgpe_get_xtol(h, &x);
    npgpe_get_no_progress_iterations(h, &p);
    assert_true(n == 123 && t == -4.5 && x == 1e-3 && p == 7);
    assert_int_equal(npgpe_get_max_evaluations(h, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_target_return(h, INFINITY), NPGPE_OK); /* off again */
    for (int r = NPGPE_STOP_NONE; r <= NPGPE_STOP_NO_PROGRESS; ++r)
        assert_string_not_equal(npgpe_stop_reason_string((npgpe_stop_reason)r), "unknown stop reason");
    npgpe_destroy(h);
}

/* The best told so far is the largest return the test saw, with the very theta
 * it was handed; ties keep the earlier. */
static void test_best_is_the_largest_return_told_and_its_theta(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    npgpe *h = make(NPGPE_NEWTON, 3, 20, 5);
    double theta[3], best_theta[3] = {0}, got_theta[3], got = 0;
    assert_int_equal(npgpe_get_best(h, got_theta, &got), NPGPE_ESTATE);
    assert_true(strlen(npgpe_last_error(h)) > 0);
    double best = -INFINITY;
    for (int it = 0; it < 3; ++it) {
        while (npgpe_asks_left(h) > 0) {
            const double r = ask_tell(h, &q, theta);
            if (r > best) {
                best = r;
                memcpy(best_theta, theta, sizeof theta);
            }
        }
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        assert_int_equal(npgpe_get_best(h, got_theta, &got), NPGPE_OK);
        assert_true(got == best);
        assert_memory_equal(got_theta, best_theta, sizeof theta);
    }
    assert_int_equal(npgpe_get_best(h, NULL, NULL), NPGPE_OK);
    assert_int_equal(npgpe_evaluations(h), 60);
    /* A tie does not replace the best. */
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_int_equal(npgpe_report_return(h, id, best), NPGPE_OK);
    assert_int_equal(npgpe_get_best(h, got_theta, &got), NPGPE_OK);
    assert_memory_equal(got_theta, best_theta, sizeof theta);
    npgpe_destroy(h);
}

/* A budget of 25 with batches of 10: the third batch is cut after 5 asks,
 * counting samples asked and not yet told, and asking past it is ESTATE. */
static void test_budget_caps_asks_mid_batch(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    npgpe *h = make(NPGPE_NEWTON, 2, 10, 3);
    assert_int_equal(npgpe_set_max_evaluations(h, 25), NPGPE_OK);
    double theta[2 * 10];
    for (int it = 0; it < 2; ++it) {
        assert_int_equal(npgpe_asks_left(h), 10);
        assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    }
    assert_int_equal(npgpe_asks_left(h), 5);
    uint64_t ids[10];
    assert_int_equal(npgpe_sample_batch(h, 3, theta, ids), NPGPE_OK);
    assert_int_equal(npgpe_asks_left(h), 2); /* 3 outstanding count against it */
    assert_int_equal(npgpe_sample_batch(h, 3, theta, ids + 3), NPGPE_ESTATE);
    assert_non_null(strstr(npgpe_last_error(h), "budget"));
    assert_int_equal(npgpe_pending(h), 3); /* all or nothing */
    for (int k = 0; k < 3; ++k)
        assert_int_equal(npgpe_report_return(h, ids[k], quadratic_value(&q, theta + 2 * k)), NPGPE_OK);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    ask_tell(h, &q, theta);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    ask_tell(h, &q, theta);
    assert_int_equal(npgpe_evaluations(h), 25);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_MAX_EVALUATIONS);
    assert_int_equal(npgpe_asks_left(h), 0);
    assert_int_equal(npgpe_sample(h, theta, ids), NPGPE_ESTATE);
    /* Raising the budget lets the run go on. */
    assert_int_equal(npgpe_set_max_evaluations(h, 30), NPGPE_OK);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    assert_int_equal(npgpe_asks_left(h), 5);
    npgpe_destroy(h);
}

/* A budget of exactly two batches: once the second batch is told its step is
 * still due (it costs no evaluation), and only after it does the run stop. */
static void test_budget_lets_the_paid_for_step_be_taken(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    npgpe *h = make(NPGPE_NEWTON, 2, 10, 3);
    assert_int_equal(npgpe_set_max_evaluations(h, 20), NPGPE_OK);
    double theta[2];
    for (int it = 0; it < 2; ++it) {
        for (int k = 0; k < 10; ++k)
            ask_tell(h, &q, theta);
        assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
        assert_int_equal(npgpe_asks_left(h), 0);
        assert_int_equal(npgpe_step(h), NPGPE_OK);
    }
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_MAX_EVALUATIONS);
    assert_int_equal(npgpe_iteration(h), 2);
    npgpe_destroy(h);
}

/* A budget that ends inside a line search: after the batch of 10 the search
 * wants its candidates, the budget allows one, and then the run stops with
 * the iteration unfinished. */
static void test_budget_hit_mid_line_search(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    npgpe *h = make(NPGPE_NEWTON, 2, 10, 4);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(npgpe_set_max_evaluations(h, 11), NPGPE_OK);
    assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 0); /* the search phase */
    assert_int_equal(npgpe_asks_left(h), 1);
    double theta[4];
    uint64_t ids[2];
    assert_int_equal(npgpe_sample_batch(h, 2, theta, ids), NPGPE_ESTATE);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    ask_tell(h, &q, theta);
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_MAX_EVALUATIONS);
    assert_int_equal(npgpe_asks_left(h), 0);
    assert_int_equal(npgpe_iteration(h), 0);
    npgpe_destroy(h);
}

/* The target stops between asks: right after the first told return >= target,
 * mid-batch. */
static void test_target_stops_right_after_the_return_that_reaches_it(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    npgpe *h = make(NPGPE_NEWTON, 2, 40, 8);
    /* The first batch's returns, from a twin handle, set a target that one
     * sample in its middle reaches. */
    npgpe *twin = make(NPGPE_NEWTON, 2, 40, 8);
    double theta[2], r[40];
    for (int k = 0; k < 40; ++k)
        r[k] = ask_tell(twin, &q, theta);
    int first = -1;
    double target = r[10];
    for (int k = 0; k < 40; ++k)
        if (r[k] > target)
            target = r[k];
    for (int k = 0; k < 40 && first < 0; ++k)
        if (r[k] >= target)
            first = k;
    npgpe_destroy(twin);
    assert_int_equal(npgpe_set_target_return(h, target), NPGPE_OK);
    for (int k = 0; k <= first; ++k) {
        assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
        assert_true(ask_tell(h, &q, theta) == r[k]);
    }
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_TARGET);
    double best;
    npgpe_get_best(h, NULL, &best);
    assert_true(best == target);
    npgpe_destroy(h);
}

/* XTOL holds exactly when the last step moved every coordinate by less than
 * xtol sigma, measured by the test from the means before and after. */
static void test_xtol_matches_the_step_measured_from_the_means(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    npgpe *h = make(NPGPE_NEWTON, 2, 200, 9);
    const double tol = 0.3;
    assert_int_equal(npgpe_set_xtol(h, tol), NPGPE_OK);
    assert_int_equal(npgpe_set_no_progress_iterations(h, 0), NPGPE_OK);
    int seen_stop = 0, seen_go = 0;
    for (int it = 0; it < 12; ++it) {
        double before[2], after[2], sigma[2];
        npgpe_get_mean(h, before);
        npgpe_get_sigma(h, sigma);
        assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        npgpe_get_mean(h, after);
        double longest = 0.0;
        for (int i = 0; i < 2; ++i)
            longest = fmax(longest, fabs(after[i] - before[i]) / sigma[i]);
        const npgpe_stop_reason want = longest < tol ? NPGPE_STOP_XTOL : NPGPE_STOP_NONE;
        assert_int_equal(npgpe_should_stop(h), want);
        seen_stop += want == NPGPE_STOP_XTOL;
        seen_go += want == NPGPE_STOP_NONE;
    }
    assert_true(seen_stop > 0 && seen_go > 0); /* both outcomes were exercised */
    npgpe_destroy(h);
}

static double decreasing_counter(const void *ctx, const double *theta)
{
    (void)theta;
    int *calls = (int *)ctx;
    return -(double)(++*calls);
}

static double increasing_counter(const void *ctx, const double *theta)
{
    (void)theta;
    int *calls = (int *)ctx;
    return (double)(++*calls);
}

/* The NO_PROGRESS rule: an objective whose first return stays the best stops
 * after `patience` iterations that told nothing better; one that improves
 * every call never does. */
static void test_no_progress_after_patience_iterations_without_a_new_best(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_PGPE, 2, 6, 2);
    assert_int_equal(npgpe_set_no_progress_iterations(h, 3), NPGPE_OK);
    int calls = 0;
    /* Iteration 1 holds the first (best) return; 2, 3 and 4 improve nothing. */
    for (int it = 1; it <= 4; ++it) {
        assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
        assert_int_equal(run_batch(h, decreasing_counter, &calls, NULL, NULL), NPGPE_OK);
    }
    assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NO_PROGRESS);
    npgpe_destroy(h);

    h = make(NPGPE_PGPE, 2, 6, 2);
    assert_int_equal(npgpe_set_no_progress_iterations(h, 1), NPGPE_OK);
    calls = 0;
    for (int it = 0; it < 5; ++it) {
        assert_int_equal(run_batch(h, increasing_counter, &calls, NULL, NULL), NPGPE_OK);
        assert_int_equal(npgpe_should_stop(h), NPGPE_STOP_NONE);
    }
    npgpe_destroy(h);
}

/* ---- npgpe_optimize ------------------------------------------------------ */

typedef struct {
    quadratic q;
    long calls, fail_at; /* return NaN on call fail_at (1-based), 0: never */
    double last_theta[MAX_DIM];
} counted;

static double counted_objective(const double *theta, void *user)
{
    counted *c = user;
    ++c->calls;
    memcpy(c->last_theta, theta, c->q.dim * sizeof *theta);
    if (c->calls == c->fail_at)
        return NAN;
    return quadratic_value(&c->q, theta);
}

/* npgpe_optimize runs every step control to the budget: the objective is
 * called exactly max_evaluations times and the ask/tell counters agree. */
static void test_optimize_spends_exactly_the_budget_under_every_step_control(void **state)
{
    (void)state;
    for (int c = NPGPE_STEP_UNIT; c <= NPGPE_STEP_TRUST_REGION; ++c) {
        npgpe *h = make(NPGPE_NEWTON, 2, 100, 11);
        assert_int_equal(npgpe_set_step_control(h, (npgpe_step_control)c), NPGPE_OK);
        assert_int_equal(npgpe_set_max_evaluations(h, 1333), NPGPE_OK);
        counted cnt = {quadratic_make(2), 0, 0, {0}};
        npgpe_stop_reason why = NPGPE_STOP_TARGET;
        assert_int_equal(npgpe_optimize(h, counted_objective, &cnt, &why), NPGPE_OK);
        assert_int_equal(why, NPGPE_STOP_MAX_EVALUATIONS);
        assert_int_equal(cnt.calls, 1333);
        assert_int_equal(npgpe_evaluations(h), 1333);
        assert_true(npgpe_iteration(h) > 0);
        /* The mean moved towards theta* (an optimizer that works, not only counts). */
        const double mu0[2] = {0.4, -0.3};
        double mu[2];
        npgpe_get_mean(h, mu);
        print_message("step control %d: mean %g %g after %zu iterations\n", c, mu[0], mu[1], npgpe_iteration(h));
        assert_true(quadratic_value(&cnt.q, mu) > quadratic_value(&cnt.q, mu0));
        npgpe_destroy(h);
    }
}

/* A NaN from the objective ends npgpe_optimize with NPGPE_ENUMERIC and loses
 * nothing: the sample stays pending, the best so far is kept, and a second
 * call evaluates that sample again first, so that the run ends exactly where
 * an uninterrupted one does. */
static void test_optimize_nan_is_enumeric_and_resuming_loses_nothing(void **state)
{
    (void)state;
    npgpe *clean = make(NPGPE_NEWTON, 2, 20, 12), *h = make(NPGPE_NEWTON, 2, 20, 12);
    assert_int_equal(npgpe_set_step_control(clean, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    npgpe_set_max_evaluations(clean, 200);
    npgpe_set_max_evaluations(h, 200);
    counted a = {quadratic_make(2), 0, 0, {0}}, b = {quadratic_make(2), 0, 37, {0}};
    npgpe_stop_reason why;
    assert_int_equal(npgpe_optimize(clean, counted_objective, &a, &why), NPGPE_OK);

    assert_int_equal(npgpe_optimize(h, counted_objective, &b, &why), NPGPE_ENUMERIC);
    assert_int_equal(why, NPGPE_STOP_NONE);
    assert_non_null(strstr(npgpe_last_error(h), "nan"));
    assert_non_null(strstr(npgpe_last_error(h), "pending"));
    assert_int_equal(npgpe_evaluations(h), 36);
    assert_int_equal(npgpe_pending(h), 1);
    double failed_theta[2];
    memcpy(failed_theta, b.last_theta, sizeof failed_theta);
    double best;
    assert_int_equal(npgpe_get_best(h, NULL, &best), NPGPE_OK);

    b.fail_at = 0; /* the objective recovers */
    assert_int_equal(npgpe_optimize(h, counted_objective, &b, &why), NPGPE_OK);
    assert_int_equal(why, NPGPE_STOP_MAX_EVALUATIONS);
    assert_int_equal(b.calls, a.calls + 1); /* only the failed call was repeated */
    assert_same_mean(clean, h);
    double ba, bb;
    npgpe_get_best(clean, NULL, &ba);
    npgpe_get_best(h, NULL, &bb);
    assert_true(ba == bb && bb >= best);
    assert_int_equal(npgpe_iteration(clean), npgpe_iteration(h));
    npgpe_destroy(clean);
    npgpe_destroy(h);
}

/* The retried sample is the one that failed (the same theta). */
static void test_optimize_retries_the_failed_sample_first(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_PGPE, 2, 10, 13);
    npgpe_set_max_evaluations(h, 30);
    counted b = {quadratic_make(2), 0, 4, {0}};
    npgpe_stop_reason why;
    assert_int_equal(npgpe_optimize(h, counted_objective, &b, &why), NPGPE_ENUMERIC);
    double failed[2];
    memcpy(failed, b.last_theta, sizeof failed);
    b.fail_at = 5; /* the next call, the retry, fails again */
    assert_int_equal(npgpe_optimize(h, counted_objective, &b, &why), NPGPE_ENUMERIC);
    assert_memory_equal(b.last_theta, failed, sizeof failed);
    assert_int_equal(b.calls, 5);
    assert_int_equal(npgpe_evaluations(h), 3);
    npgpe_destroy(h);
}

static void test_optimize_refuses_without_objective_reason_or_criterion(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_NEWTON, 2, 10, 14);
    counted c = {quadratic_make(2), 0, 0, {0}};
    npgpe_stop_reason why = NPGPE_STOP_TARGET;
    assert_int_equal(npgpe_optimize(h, NULL, &c, &why), NPGPE_EINVAL);
    assert_non_null(strstr(npgpe_last_error(h), "objective"));
    assert_int_equal(npgpe_optimize(h, counted_objective, &c, NULL), NPGPE_EINVAL);
    assert_non_null(strstr(npgpe_last_error(h), "reason"));
    assert_int_equal(npgpe_set_no_progress_iterations(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_optimize(h, counted_objective, &c, &why), NPGPE_ESTATE);
    assert_non_null(strstr(npgpe_last_error(h), "stop criterion"));
    assert_int_equal(c.calls, 0);
    /* The default NO_PROGRESS rule alone ends a run. */
    assert_int_equal(npgpe_set_no_progress_iterations(h, 20), NPGPE_OK);
    assert_int_equal(npgpe_set_xtol(h, 1e-6), NPGPE_OK);
    assert_int_equal(npgpe_optimize(h, counted_objective, &c, &why), NPGPE_OK);
    assert_true(why == NPGPE_STOP_XTOL || why == NPGPE_STOP_NO_PROGRESS);
    npgpe_destroy(h);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_defaults_getters_and_domains),
    cmocka_unit_test(test_best_is_the_largest_return_told_and_its_theta),
    cmocka_unit_test(test_budget_caps_asks_mid_batch),
    cmocka_unit_test(test_budget_lets_the_paid_for_step_be_taken),
    cmocka_unit_test(test_budget_hit_mid_line_search),
    cmocka_unit_test(test_target_stops_right_after_the_return_that_reaches_it),
    cmocka_unit_test(test_xtol_matches_the_step_measured_from_the_means),
    cmocka_unit_test(test_no_progress_after_patience_iterations_without_a_new_best),
    cmocka_unit_test(test_optimize_spends_exactly_the_budget_under_every_step_control),
    cmocka_unit_test(test_optimize_nan_is_enumeric_and_resuming_loses_nothing),
    cmocka_unit_test(test_optimize_retries_the_failed_sample_first),
    cmocka_unit_test(test_optimize_refuses_without_objective_reason_or_criterion),
)
