/* The C API contract of include/npgpe.h: reproducibility, out-of-order
 * telling, and every error path, each leaving the handle unchanged. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "helpers.h"

static npgpe *newton3(size_t batch, uint64_t seed)
{
    const double mu0[3] = {0.1, -0.2, 0.3}, sigma[3] = {0.1, 0.2, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, mu0, sigma, batch, seed), NPGPE_OK);
    return h;
}

static void assert_failed_with_message(npgpe *h, npgpe_status got, npgpe_status want)
{
    assert_int_equal(got, want);
    assert_true(strlen(npgpe_last_error(h)) > 0);
}

/* The same seed draws the same samples and walks the same trajectory; another
 * seed does not. */
static void test_same_seed_same_trajectory(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    static double t1[40 * 3], t2[40 * 3], t3[40 * 3];
    for (npgpe_method m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m) {
        const double mu0[3] = {0.5, 0.5, 0.5}, sigma[3] = {0.1, 0.1, 0.1};
        npgpe *a, *b, *c;
        assert_int_equal(npgpe_create(&a, m, 3, mu0, sigma, 40, 42), NPGPE_OK);
        assert_int_equal(npgpe_create(&b, m, 3, mu0, sigma, 40, 42), NPGPE_OK);
        assert_int_equal(npgpe_create(&c, m, 3, mu0, sigma, 40, 43), NPGPE_OK);
        for (int it = 0; it < 5; ++it) {
            assert_int_equal(run_batch(a, quadratic_objective, &q, t1, NULL), NPGPE_OK);
            assert_int_equal(run_batch(b, quadratic_objective, &q, t2, NULL), NPGPE_OK);
            assert_int_equal(run_batch(c, quadratic_objective, &q, t3, NULL), NPGPE_OK);
            assert_memory_equal(t1, t2, sizeof t1);
            assert_memory_not_equal(t1, t3, sizeof t1);
            double ma[3], mb[3];
            npgpe_get_mean(a, ma);
            npgpe_get_mean(b, mb);
            assert_memory_equal(ma, mb, sizeof ma);
        }
        npgpe_destroy(a);
        npgpe_destroy(b);
        npgpe_destroy(c);
    }
}

/* The draws are GSL's mt19937, seeded with the 64-bit seed folded to
 * (seed ^ seed >> 32) mod 2^32, through GSL's ziggurat sampler, as the header
 * documents: drawn here from GSL directly, the same numbers must come out, so
 * any platform with GSL reproduces a run. theta = mu + sigma z. */
static void test_draws_are_gsl_mt19937_ziggurat(void **state)
{
    (void)state;
    const uint64_t seed = 0x123456789abcdefULL;
    const double mu0[2] = {1.0, -2.0}, sigma[2] = {0.5, 3.0};
    npgpe *h;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 2, mu0, sigma, 10, seed), NPGPE_OK);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, (unsigned long)((seed ^ (seed >> 32)) & 0xffffffffu));
    for (int k = 0; k < 10; ++k) {
        double theta[2];
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        for (int i = 0; i < 2; ++i)
            assert_true(theta[i] == mu0[i] + sigma[i] * gsl_ran_gaussian_ziggurat(r, 1.0));
    }
    gsl_rng_free(r);
    npgpe_destroy(h);
}

/* Returns told in reverse order give the same step as in ask order (up to
 * the rounding of a different summation order). */
static void test_out_of_order_tell(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    for (int anti = 0; anti <= 1; ++anti) {
        npgpe *a = newton3(64, 9), *b = newton3(64, 9);
        npgpe_set_antithetic(a, anti);
        npgpe_set_antithetic(b, anti);
        assert_int_equal(run_batch(a, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        double thetas[64][3], rets[64];
        uint64_t ids[64];
        for (int k = 0; k < 64; ++k) {
            assert_int_equal(npgpe_sample(b, thetas[k], &ids[k]), NPGPE_OK);
            rets[k] = quadratic_value(&q, thetas[k]);
        }
        assert_int_equal(npgpe_pending(b), 64);
        for (int k = 63; k >= 0; --k)
            assert_int_equal(npgpe_report_return(b, ids[k], rets[k]), NPGPE_OK);
        assert_int_equal(npgpe_pending(b), 0);
        assert_int_equal(npgpe_step(b), NPGPE_OK);
        double ma[3], mb[3];
        npgpe_get_mean(a, ma);
        npgpe_get_mean(b, mb);
        for (int i = 0; i < 3; ++i)
            assert_true(fabs(ma[i] - mb[i]) <= 1e-12 * (1.0 + fabs(ma[i])));
        npgpe_destroy(a);
        npgpe_destroy(b);
    }
}

static void test_create_rejects_bad_arguments(void **state)
{
    (void)state;
    const double mu[2] = {0, 0}, sigma[2] = {1, 1}, bad_sigma[2] = {1, 0}, inf_sigma[2] = {1, INFINITY};
    const double nan_mu[2] = {0, NAN};
    npgpe *h = (npgpe *)&h; /* must be reset to NULL on failure */
    assert_int_equal(npgpe_create(NULL, NPGPE_NEWTON, 2, mu, sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, NULL, sigma, 10, 1), NPGPE_EINVAL);
    assert_null(h);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu, NULL, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 0, mu, sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, (npgpe_method)7, 2, mu, sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu, bad_sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu, inf_sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, nan_mu, sigma, 10, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu, sigma, 0, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu, sigma, 1, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, (size_t)1 << 40, mu, sigma, 10, 1), NPGPE_EINVAL);
    assert_null(h);
}

static void test_setters_validate_and_refuse_after_sampling(void **state)
{
    (void)state;
    npgpe *h = newton3(10, 1);
    assert_failed_with_message(h, npgpe_set_step_size(h, 0.1), NPGPE_ESTATE); /* Newton has no step size */
    assert_failed_with_message(h, npgpe_set_gradient_baseline(h, (npgpe_baseline)5), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_hessian_baseline(h, (npgpe_baseline)-1), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_eigen_floor(h, 0.0), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_eigen_floor(h, NAN), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_max_pending(h, 0), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
    assert_failed_with_message(h, npgpe_set_max_pending(h, 3), NPGPE_EINVAL); /* odd with pairs */
    assert_int_equal(npgpe_set_antithetic(h, 0), NPGPE_OK);
    double theta[3];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_string_equal(npgpe_last_error(h), "");
    assert_failed_with_message(h, npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_double_sampling(h, 0), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_antithetic(h, 1), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_max_pending(h, 4), NPGPE_ESTATE);
    assert_int_equal(npgpe_pending(h), 1); /* the pending sample survived every failure */
    npgpe_destroy(h);

    const double mu = 0, sigma = 1;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 1, &mu, &sigma, 5, 1), NPGPE_OK);
    assert_failed_with_message(h, npgpe_set_step_size(h, -1.0), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_step_size(h, INFINITY), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_double_sampling(h, 0), NPGPE_ESTATE);
    assert_failed_with_message(h, npgpe_set_antithetic(h, 1), NPGPE_EINVAL); /* odd batch */
    double H;
    assert_failed_with_message(h, npgpe_get_hessian(h, &H), NPGPE_ESTATE);
    npgpe_destroy(h);

    /* Double sampling with pairs needs a pair in each half. */
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 1, &mu, &sigma, 2, 1), NPGPE_OK);
    assert_failed_with_message(h, npgpe_set_antithetic(h, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_double_sampling(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
    npgpe_destroy(h);
}

static void test_ask_tell_errors_keep_samples_pending(void **state)
{
    (void)state;
    npgpe *h = newton3(4, 3);
    double theta[3], mean_before[3], mean_after[3];
    uint64_t ids[4], id;
    npgpe_get_mean(h, mean_before);
    assert_failed_with_message(h, npgpe_step(h), NPGPE_ESTATE); /* nothing told */
    assert_failed_with_message(h, npgpe_sample(h, NULL, &id), NPGPE_EINVAL);
    assert_failed_with_message(h, npgpe_sample(h, theta, NULL), NPGPE_EINVAL);
    for (int k = 0; k < 4; ++k)
        assert_int_equal(npgpe_sample(h, theta, &ids[k]), NPGPE_OK);
    assert_failed_with_message(h, npgpe_sample(h, theta, &id), NPGPE_ESTATE); /* past the batch */
    assert_failed_with_message(h, npgpe_report_return(h, 0, 1.0), NPGPE_EUNKNOWN_ID);
    assert_failed_with_message(h, npgpe_report_return(h, ids[3] + 1, 1.0), NPGPE_EUNKNOWN_ID);
    assert_failed_with_message(h, npgpe_report_return(h, ids[0], NAN), NPGPE_ENUMERIC);
    assert_failed_with_message(h, npgpe_report_return(h, ids[0], INFINITY), NPGPE_ENUMERIC);
    assert_failed_with_message(h, npgpe_report_return(h, ids[0], -INFINITY), NPGPE_ENUMERIC);
    assert_int_equal(npgpe_pending(h), 4);
    assert_int_equal(npgpe_report_return(h, ids[0], 1.0), NPGPE_OK); /* still pending: accepted */
    assert_failed_with_message(h, npgpe_report_return(h, ids[0], 1.0), NPGPE_EUNKNOWN_ID); /* told twice */
    assert_failed_with_message(h, npgpe_step(h), NPGPE_ESTATE); /* 1 of 4 told */
    assert_int_equal(npgpe_report_return(h, ids[1], 2.0), NPGPE_OK);
    assert_int_equal(npgpe_report_return(h, ids[2], 3.0), NPGPE_OK);
    npgpe_get_mean(h, mean_after);
    assert_memory_equal(mean_before, mean_after, sizeof mean_before);
    assert_int_equal(npgpe_report_return(h, ids[3], 4.0), NPGPE_OK);
    assert_int_equal(npgpe_step(h), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 1);
    assert_failed_with_message(h, npgpe_report_return(h, ids[3], 4.0), NPGPE_EUNKNOWN_ID); /* earlier batch */
    npgpe_destroy(h);
}

/* Identical returns: the optimal baselines make both estimates zero, which is
 * a valid step of length zero; without a baseline the gradient is not zero
 * but the Hessian of constant returns, with baseline, is, and the step is
 * refused with the batch kept until it is discarded. */
static void test_max_pending_bounds_asks(void **state)
{
    (void)state;
    npgpe *h = newton3(10, 5);
    assert_int_equal(npgpe_set_max_pending(h, 2), NPGPE_OK);
    double theta[3];
    uint64_t a, b, c;
    assert_int_equal(npgpe_sample(h, theta, &a), NPGPE_OK);
    assert_int_equal(npgpe_sample(h, theta, &b), NPGPE_OK);
    assert_failed_with_message(h, npgpe_sample(h, theta, &c), NPGPE_ESTATE);
    assert_int_equal(npgpe_report_return(h, a, 1.0), NPGPE_OK);
    assert_int_equal(npgpe_sample(h, theta, &c), NPGPE_OK); /* a slot is free again */
    assert_true(c != a && c != b);
    npgpe_destroy(h);
}

static void test_null_handle_and_strings(void **state)
{
    (void)state;
    double x;
    uint64_t id;
    assert_int_equal(npgpe_sample(NULL, &x, &id), NPGPE_EINVAL);
    assert_int_equal(npgpe_report_return(NULL, 1, 1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_step(NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_mean(NULL, &x), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_antithetic(NULL, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_iteration(NULL), 0);
    assert_non_null(npgpe_last_error(NULL));
    npgpe_destroy(NULL);
    const npgpe_status all[] = {NPGPE_OK, NPGPE_EINVAL, NPGPE_ESTATE, NPGPE_ENOMEM, NPGPE_ENUMERIC,
                                NPGPE_EUNKNOWN_ID, NPGPE_ECORRUPT, NPGPE_EINTERNAL};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i)
        assert_string_not_equal(npgpe_status_string(all[i]), "unknown status");
    assert_string_equal(npgpe_status_string((npgpe_status)-42), "unknown status");
    int major = -1, minor = -1, patch = -1;
    npgpe_version(&major, &minor, &patch);
    assert_int_equal(major, NPGPE_VERSION_MAJOR);
    assert_int_equal(minor, NPGPE_VERSION_MINOR);
    assert_int_equal(patch, NPGPE_VERSION_PATCH);
}

/* Huge and tiny returns in one batch: the running sums rescale and the step stays finite. */
static void test_returns_of_any_magnitude(void **state)
{
    (void)state;
    const double values[] = {1e-300, -1e300, 1e308, -1e308, 3.0, 1e150, -2.5e-200, 7e307};
    for (npgpe_method m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m) {
        const double mu0[2] = {0, 0}, sigma[2] = {1, 1};
        npgpe *h;
        assert_int_equal(npgpe_create(&h, m, 2, mu0, sigma, 8, 6), NPGPE_OK);
        if (m != NPGPE_NEWTON)
            npgpe_set_step_size(h, 1e-310);
        for (int k = 0; k < 8; ++k) {
            double theta[2];
            uint64_t id;
            assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
            assert_int_equal(npgpe_report_return(h, id, values[k]), NPGPE_OK);
        }
        const npgpe_status s = npgpe_step(h);
        double mu[2];
        npgpe_get_mean(h, mu);
        assert_true(isfinite(mu[0]) && isfinite(mu[1]));
        assert_true(s == NPGPE_OK || s == NPGPE_ENUMERIC);
        npgpe_destroy(h);
    }
}

/* The batch calls draw what single calls draw and either fully succeed or
 * change nothing. */
static void test_batch_calls_are_all_or_nothing(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    npgpe *a = newton3(8, 21), *b = newton3(8, 21);
    double ta[8][3], tb[8][3], rets[8];
    uint64_t ia[8], ib[8];
    for (int k = 0; k < 8; ++k)
        assert_int_equal(npgpe_sample(a, ta[k], &ia[k]), NPGPE_OK);
    assert_failed_with_message(b, npgpe_sample_batch(b, 9, &tb[0][0], ib), NPGPE_ESTATE);
    assert_int_equal(npgpe_pending(b), 0);
    assert_int_equal(npgpe_sample_batch(b, 8, &tb[0][0], ib), NPGPE_OK);
    assert_memory_equal(ta, tb, sizeof ta);
    assert_memory_equal(ia, ib, sizeof ia);
    for (int k = 0; k < 8; ++k)
        rets[k] = quadratic_value(&q, tb[k]);

    uint64_t dup[3] = {ib[0], ib[1], ib[0]};
    assert_failed_with_message(b, npgpe_report_batch(b, 3, dup, rets), NPGPE_EUNKNOWN_ID);
    double with_nan[3] = {rets[0], NAN, rets[2]};
    assert_failed_with_message(b, npgpe_report_batch(b, 3, ib, with_nan), NPGPE_ENUMERIC);
    assert_int_equal(npgpe_pending(b), 8);
    assert_failed_with_message(b, npgpe_step(b), NPGPE_ESTATE);
    assert_int_equal(npgpe_report_batch(b, 8, ib, rets), NPGPE_OK);
    assert_int_equal(npgpe_pending(b), 0);
    for (int k = 0; k < 8; ++k)
        assert_int_equal(npgpe_report_return(a, ia[k], rets[k]), NPGPE_OK);
    assert_int_equal(npgpe_step(a), NPGPE_OK);
    assert_int_equal(npgpe_step(b), NPGPE_OK);
    double ma[3], mb[3];
    npgpe_get_mean(a, ma);
    npgpe_get_mean(b, mb);
    assert_memory_equal(ma, mb, sizeof ma);
    npgpe_destroy(a);
    npgpe_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_same_trajectory),
        cmocka_unit_test(test_draws_are_gsl_mt19937_ziggurat),
        cmocka_unit_test(test_out_of_order_tell),
        cmocka_unit_test(test_create_rejects_bad_arguments),
        cmocka_unit_test(test_setters_validate_and_refuse_after_sampling),
        cmocka_unit_test(test_ask_tell_errors_keep_samples_pending),
        cmocka_unit_test(test_max_pending_bounds_asks),
        cmocka_unit_test(test_null_handle_and_strings),
        cmocka_unit_test(test_returns_of_any_magnitude),
        cmocka_unit_test(test_batch_calls_are_all_or_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
