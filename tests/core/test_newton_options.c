/* The options beyond the paper: the regression estimator, step-length
 * control (line search, trust region) driven through npgpe_asks_left, and
 * adaptive exploration. Each is checked against a closed form. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "helpers.h"

static double distance_to_optimum(const quadratic *q, const double *mu)
{
    double s = 0;
    for (size_t i = 0; i < q->dim; ++i)
        s += (mu[i] - q->theta_star[i]) * (mu[i] - q->theta_star[i]);
    return sqrt(s);
}

/* R = c + b^T z + 1/2 z^T C z holds exactly for a quadratic J, so the fit from
 * p = (d+1)(d+2)/2 samples (the fewest that determine it) recovers the true
 * gradient and Hessian, and one Newton step lands on theta*. */
static void test_regression_exact_on_quadratic_from_minimum_samples(void **state)
{
    (void)state;
    const size_t dims[] = {1, 3, 6};
    for (size_t di = 0; di < 3; ++di) {
        const size_t d = dims[di], p = (d + 1) * (d + 2) / 2;
        quadratic q = quadratic_make(d);
        double mu0[MAX_DIM], sigma[MAX_DIM], mu1[MAX_DIM], grad[MAX_DIM], truth[MAX_DIM];
        double H[MAX_DIM * MAX_DIM];
        for (size_t i = 0; i < d; ++i) {
            mu0[i] = q.theta_star[i] + 2.0 - 0.5 * (double)i;
            sigma[i] = 0.1 * (double)(i + 1);
        }
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, p, 3), NPGPE_OK);
        assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
        assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        unsigned flags = 99;
        npgpe_get_step_flags(h, &flags);
        assert_int_equal(flags & NPGPE_FLAG_SCORE_FALLBACK, 0);
        npgpe_get_gradient(h, grad);
        npgpe_get_hessian(h, H);
        quadratic_gradient(&q, mu0, truth);
        for (size_t i = 0; i < d; ++i)
            assert_true(fabs(grad[i] - truth[i]) <= 1e-7 * (1.0 + fabs(truth[i])));
        for (size_t i = 0; i < d * d; ++i)
            assert_true(fabs(H[i] + q.M[i]) <= 1e-7 * (1.0 + fabs(q.M[i])));
        npgpe_get_mean(h, mu1);
        assert_true(distance_to_optimum(&q, mu1) <= 1e-7 * distance_to_optimum(&q, mu0));
        npgpe_destroy(h);
    }
}

/* Mirrored pairs give the even part of the basis only p/2 distinct rows: with
 * batch = p in d = 2 the design is rank deficient, and the step falls back to
 * Eq. (2) and says so. */
static void test_regression_falls_back_on_rank_deficient_design(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    const double mu0[2] = {1.0, 1.0}, sigma[2] = {0.2, 0.2};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 6, 8), NPGPE_OK);
    assert_int_equal(npgpe_set_double_sampling(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    unsigned flags = 0;
    npgpe_get_step_flags(h, &flags);
    assert_true(flags & NPGPE_FLAG_SCORE_FALLBACK);
    double mu1[2];
    npgpe_get_mean(h, mu1);
    assert_true(isfinite(mu1[0]) && isfinite(mu1[1]));
    npgpe_destroy(h);
}

static void test_regression_options_validated(void **state)
{
    (void)state;
    double mu[31] = {0}, sigma[31];
    for (int i = 0; i < 31; ++i)
        sigma[i] = 1.0;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 31, mu, sigma, 1000, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_EINVAL); /* dim > 30 */
    npgpe_destroy(h);
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, mu, sigma, 9, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    double theta[3];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_EINVAL); /* batch 9 < 10 without sample reuse */
    assert_int_equal(npgpe_set_estimator(h, (npgpe_estimator)3), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_step_control(h, (npgpe_step_control)3), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_candidate_evaluations(h, 0), NPGPE_EINVAL);
    assert_true(strlen(npgpe_last_error(h)) > 0);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_SCORE), NPGPE_OK);
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    npgpe_destroy(h);
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 3, mu, sigma, 100, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_ESTATE);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_ESTATE);
    assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK); /* any method */
    npgpe_destroy(h);
}

static double lqr95(const void *ctx, const double *theta) { (void)ctx; return lqr_return(*theta, 0.95); }

/* On a deterministic objective the line search never accepts a worse mean:
 * J(mu) never decreases, even with the noisy score-function Newton direction
 * of a small batch (which is often modified, and too long or too short). */
static void test_line_search_never_accepts_a_worse_mean(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        npgpe *h = lqr_newton_handle(40, seed);
        assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
        double mu = LQR_MU0, best = lqr_return(LQR_MU0, 0.95);
        for (int it = 0; it < 30; ++it) {
            run_iteration(h, lqr95, NULL);
            npgpe_get_mean(h, &mu);
            const double j = lqr_return(mu, 0.95);
            assert_true(j >= best);
            best = j;
        }
        assert_true(fabs(mu + 0.603732) < 0.01);
        npgpe_destroy(h);
    }
}

/* The protocol: a step that has estimated the direction moves the handle to a
 * candidate phase (iteration unchanged, asks left again), whose asks are the
 * candidate means mu + t Delta exactly; the first candidate is the unit step. */
static void test_line_search_protocol(void **state)
{
    (void)state;
    quadratic q = quadratic_make(2);
    const double mu0[2] = {1.0, 2.0}, sigma[2] = {0.1, 0.1};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 6, 4), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(npgpe_asks_left(h), 6);
    assert_int_equal(run_phase(h, quadratic_objective, &q, NULL), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 0);
    assert_int_equal(npgpe_asks_left(h), 2); /* f(0) is not known yet: the mean, then t = 1 */
    double theta[2];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_memory_equal(theta, mu0, sizeof theta); /* t = 0 */
    assert_int_equal(npgpe_report_return(h, id, quadratic_value(&q, theta)), NPGPE_OK);
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    for (int i = 0; i < 2; ++i) /* the exact Newton step of a quadratic: theta* */
        assert_true(fabs(theta[i] - q.theta_star[i]) < 1e-8);
    assert_int_equal(npgpe_report_return(h, id, quadratic_value(&q, theta)), NPGPE_OK);
    assert_int_equal(npgpe_step(h), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 0); /* t = 1 was accepted; t = 2 is tried */
    assert_int_equal(npgpe_asks_left(h), 1);
    assert_int_equal(run_phase(h, quadratic_objective, &q, NULL), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 1); /* t = 2 was worse: the search ends at t = 1 */
    double t = 0, mu[2];
    npgpe_get_step_length(h, &t);
    assert_true(t == 1.0);
    npgpe_get_mean(h, mu);
    assert_true(distance_to_optimum(&q, mu) < 1e-8);
    assert_int_equal(npgpe_asks_left(h), 6); /* the next batch */
    npgpe_destroy(h);
}

typedef struct {
    quadratic q;
    gsl_rng *rng;
    double noise;
} polar_noisy_quadratic; /* gsl_ran_gaussian draws, where helpers.h has ziggurat ones */

static double noisy_value(const void *ctx, const double *theta)
{
    const polar_noisy_quadratic *n = ctx;
    return quadratic_value(&n->q, theta) + gsl_ran_gaussian(n->rng, n->noise);
}

/* With additive noise of standard deviation 0.1 the trust region keeps the
 * regression-Newton iteration stable: from 3 away, every seed ends within
 * 0.1 of theta* (the fit of 2p = 20 noisy returns has a gradient error of
 * order 0.1 / sigma / sqrt(20) ~ 0.2 and a step error ~ 0.2 / lambda_min). */
static void test_trust_region_converges_with_noisy_returns(void **state)
{
    (void)state;
    polar_noisy_quadratic n = {quadratic_make(3), gsl_rng_alloc(gsl_rng_mt19937), 0.1};
    for (uint64_t seed = 1; seed <= 5; ++seed) {
        gsl_rng_set(n.rng, seed);
        double mu0[3], sigma[3] = {0.5, 0.5, 0.5}, mu[3];
        for (int i = 0; i < 3; ++i)
            mu0[i] = n.q.theta_star[i] + (i == 0 ? 3.0 : -1.0);
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, mu0, sigma, 40, seed), NPGPE_OK);
        assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
        assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_TRUST_REGION), NPGPE_OK);
        assert_int_equal(npgpe_set_candidate_evaluations(h, 4), NPGPE_OK);
        for (int it = 0; it < 15; ++it)
            run_iteration(h, noisy_value, &n);
        npgpe_get_mean(h, mu);
        print_message("seed %llu: distance %.4f\n", (unsigned long long)seed, distance_to_optimum(&n.q, mu));
        assert_true(distance_to_optimum(&n.q, mu) < 0.1);
        npgpe_destroy(h);
    }
    gsl_rng_free(n.rng);
}

/* At the optimum of a quadratic the exact regression-Newton step is zero, so
 * sigma halves each iteration (the rule's lower clamp): 0.5 * 2^-8 after 8.
 * Far from it the first step is long, but sigma never grows beyond sigma0. */
static void test_sigma_adaptation_narrows_at_optimum_and_never_exceeds_sigma0(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    double sigma0[3] = {0.5, 0.5, 0.5}, sigma[3], far[3];
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, q.theta_star, sigma0, 20, 2), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
    for (int it = 0; it < 8; ++it)
        assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    npgpe_get_sigma(h, sigma);
    for (int i = 0; i < 3; ++i)
        assert_true(fabs(sigma[i] - 0.5 / 256.0) < 1e-15);
    npgpe_destroy(h);

    for (int i = 0; i < 3; ++i)
        far[i] = q.theta_star[i] + 20.0;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, far, sigma0, 20, 2), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
    assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    npgpe_get_sigma(h, sigma);
    for (int i = 0; i < 3; ++i)
        assert_true(sigma[i] == sigma0[i]); /* the step is 20 / 0.5 = 40 sigma long */
    npgpe_destroy(h);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_regression_exact_on_quadratic_from_minimum_samples),
    cmocka_unit_test(test_regression_falls_back_on_rank_deficient_design),
    cmocka_unit_test(test_regression_options_validated),
    cmocka_unit_test(test_line_search_never_accepts_a_worse_mean),
    cmocka_unit_test(test_line_search_protocol),
    cmocka_unit_test(test_trust_region_converges_with_noisy_returns),
    cmocka_unit_test(test_sigma_adaptation_narrows_at_optimum_and_never_exceeds_sigma0),
)
