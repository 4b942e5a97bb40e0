/* Sample reuse, the noise estimate and the noise floor of sigma, against
 * truths the library does not compute: the closed-form gradient and Hessian
 * of a quadratic, a noise level the test draws itself, and the curvature of
 * that quadratic. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>

#include <cmocka.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "helpers.h"

static double relative_error(const double *a, const double *b, size_t n)
{
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < n; ++i) {
        num += (a[i] - b[i]) * (a[i] - b[i]);
        den += b[i] * b[i];
    }
    return sqrt(num / (den > 0 ? den : 1.0));
}

/* d = 3: the fit has p = 10 coefficients; the batch is 4. The first
 * iteration gathers batches at mu0 until d + 2 = 5 samples determine the
 * least Frobenius norm model: two batches, 8 samples, fewer than p. The
 * second, from where that model's Newton step led, needs a single batch of 4
 * new samples: with the 8 old ones, within the reuse radius, they determine
 * the least-squares fit, exact on a quadratic, so the gradient and Hessian
 * equal -M (mu - theta*) and -M and the Newton step lands on theta*. The
 * third, again from 4 new samples, finds a zero gradient there. */
static void test_reuse_fits_a_quadratic_exactly_from_fewer_new_samples(void **state)
{
    (void)state;
    const size_t d = 3, p = (d + 1) * (d + 2) / 2, batch = 4;
    const quadratic q = quadratic_make(d);
    double mu0[MAX_DIM], sigma[MAX_DIM], g[MAX_DIM], g_exact[MAX_DIM], H[MAX_DIM * MAX_DIM], mu[MAX_DIM];
    for (size_t i = 0; i < d; ++i) {
        sigma[i] = 0.5;
        mu0[i] = q.theta_star[i] + 0.3; /* 0.6 sigma from the optimum in each coordinate */
    }
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, batch, 7), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    double theta[MAX_DIM];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_EINVAL); /* batch < p without reuse */
    assert_int_equal(npgpe_set_sample_reuse(h, p - 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_sample_reuse(h, 3 * p), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);

    const size_t first = run_iteration(h, quadratic_objective, &q);
    assert_int_equal(first, 8); /* two batches: the first is fewer than d + 2 samples */
    assert_true(first < p);
    double mu1[MAX_DIM];
    assert_int_equal(npgpe_get_mean(h, mu1), NPGPE_OK);

    const size_t second = run_iteration(h, quadratic_objective, &q);
    assert_int_equal(second, batch);
    assert_int_equal(npgpe_get_gradient(h, g), NPGPE_OK);
    assert_int_equal(npgpe_get_hessian(h, H), NPGPE_OK);
    quadratic_gradient(&q, mu1, g_exact);
    assert_true(relative_error(g, g_exact, d) < 1e-8);
    for (size_t k = 0; k < d * d; ++k)
        assert_true(fabs(H[k] + q.M[k]) < 1e-8);
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK); /* the exact Newton step lands on theta* */
    assert_true(relative_error(mu, q.theta_star, d) < 1e-8);

    const size_t third = run_iteration(h, quadratic_objective, &q);
    assert_int_equal(third, batch);
    assert_int_equal(npgpe_get_gradient(h, g), NPGPE_OK);
    assert_int_equal(npgpe_get_hessian(h, H), NPGPE_OK);
    for (size_t i = 0; i < d; ++i)
        assert_true(fabs(g[i]) < 1e-8);
    for (size_t k = 0; k < d * d; ++k)
        assert_true(fabs(H[k] + q.M[k]) < 1e-8);
    double s;
    assert_int_equal(npgpe_get_noise_estimate(h, &s), NPGPE_OK);
    assert_true(s < 1e-8 * q.c); /* no noise: the residuals are rounding */
    npgpe_destroy(h);
}

/* One fit of n = 2000 noisy returns of a quadratic in d = 2 (p = 6): the
 * residual sd estimates the noise sd s with relative standard error
 * 1 / sqrt(2 (n - p)) = 1.6 %; the test allows 4 of them. */
static void test_noise_estimate_matches_the_known_noise_level(void **state)
{
    (void)state;
    const size_t d = 2, n = 2000, p = 6;
    const quadratic q = quadratic_make(d);
    const noisy_quadratic nq = noisy_make(&q, 99, 0.7);
    const double mu0[2] = {0.5, 0.5}, sigma[2] = {0.3, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, n, 11), NPGPE_OK);
    double s = -1.0;
    assert_int_equal(npgpe_get_noise_estimate(h, &s), NPGPE_ESTATE); /* none before a fit */
    assert_true(s == -1.0);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(run_batch(h, noisy_objective, &nq, NULL, NULL), NPGPE_OK);
    assert_int_equal(npgpe_get_noise_estimate(h, &s), NPGPE_OK);
    const double rse = 1.0 / sqrt(2.0 * (double)(n - p));
    assert_true(fabs(s / nq.sd - 1.0) < 4.0 * rse);
    npgpe_destroy(h);
    noisy_free(&nq);
}

/* The recommended handle on a noisy quadratic (d = 2, noise sd 2): sigma
 * adaptation would shrink sigma as the steps shorten near theta*, but never
 * below min(sqrt(sqrt(2) s / |H_ii|), sigma0_i), the sigma at which the
 * curvature signal of an antithetic pair's sum, R(mu + sigma z) +
 * R(mu - sigma z) - 2 R(mu) = |H_ii| sigma_i^2 for z = e_i, equals that
 * sum's noise sd sqrt(2) s. Checked after every
 * iteration that has a noise estimate against the handle's own s and H, and
 * at the end against the true noise and curvature (s within 25 %, the bound then within 12 %: 0.8 slack). */
static void test_sigma_never_falls_below_its_noise_bound(void **state)
{
    (void)state;
    const size_t d = 2;
    const quadratic q = quadratic_make(d);
    const noisy_quadratic nq = noisy_make(&q, 5, 2.0);
    const double mu0[2] = {1.5, 1.5}, sigma0[2] = {1.0, 1.0};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, d, mu0, sigma0, 3), NPGPE_OK);
    double sigma[MAX_DIM], H[MAX_DIM * MAX_DIM], s = 0.0;
    int shrunk = 0;
    for (int it = 0; it < 200; ++it) {
        run_iteration(h, noisy_objective, &nq);
        assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
        assert_int_equal(npgpe_get_hessian(h, H), NPGPE_OK);
        if (npgpe_get_noise_estimate(h, &s) == NPGPE_ESTATE) {
            /* Only before the first least-squares fit: a least-norm model
             * interpolates its samples and has no residuals to tell the noise. */
            assert_true(it < 3);
            continue;
        }
        for (size_t i = 0; i < d; ++i) {
            const double bound = fmin(sqrt(sqrt(2.0) * s / fabs(H[i * d + i])), sigma0[i]);
            assert_true(sigma[i] >= bound * (1.0 - 1e-12));
            shrunk |= sigma[i] < sigma0[i];
        }
    }
    assert_true(fabs(s / nq.sd - 1.0) < 0.25);
    for (size_t i = 0; i < d; ++i) {
        const double truth = fmin(sqrt(sqrt(2.0) * nq.sd / q.M[i * d + i]), sigma0[i]);
        assert_true(sigma[i] >= 0.8 * truth);
    }
    (void)shrunk;
    npgpe_destroy(h);
    noisy_free(&nq);
}

/* npgpe_create_recommended: its batch and ring, its refusals, and that it
 * reaches the closed-form optimum of a deterministic quadratic in fewer than
 * 2p returns, its first step improving J from a single batch of fewer than p. */
static void test_recommended_handle_converges_on_a_quadratic(void **state)
{
    (void)state;
    const size_t d = 4, p = 15;
    const quadratic q = quadratic_make(d);
    const double mu0[4] = {1, 1, 1, 1}, sigma0[4] = {0.5, 0.5, 0.5, 0.5};
    npgpe *h = (npgpe *)&h;
    assert_int_equal(npgpe_create_recommended(&h, 31, mu0, sigma0, 1), NPGPE_EINVAL);
    assert_null(h);
    assert_int_equal(npgpe_create_recommended(NULL, d, mu0, sigma0, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create_recommended(&h, d, NULL, sigma0, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_create_recommended(&h, d, mu0, sigma0, 1), NPGPE_OK);
    assert_int_equal(npgpe_batch_size(h), 6); /* the smallest even number >= d + 1 */
    double ring = 0.0; /* the header's ring of 6 (d+1)(d+2)/2 samples */
    assert_int_equal(npgpe_get_option(h, NPGPE_OPTION_SAMPLE_REUSE, &ring), NPGPE_OK);
    assert_true(ring == 6.0 * (double)p);
    size_t patience = 0; /* the header's: five stages of 20 (sigma0, 4, 16, 64, 100 sigma0) */
    assert_int_equal(npgpe_get_no_progress_iterations(h, &patience), NPGPE_OK);
    assert_int_equal(patience, 100);
    double mu[4];
    /* One batch of 6 >= d + 2 gives the least-norm model; the line search
     * along its Newton direction accepts only a mean that improves J. */
    size_t told = run_iteration(h, quadratic_objective, &q);
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    assert_true(quadratic_value(&q, mu) > quadratic_value(&q, mu0));
    /* Once the ring holds p samples the fit is exact and the line search
     * accepts the exact Newton step. */
    for (int it = 0; it < 4 && relative_error(mu, q.theta_star, d) >= 1e-8; ++it) {
        told += run_iteration(h, quadratic_objective, &q);
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    }
    assert_true(relative_error(mu, q.theta_star, d) < 1e-8);
    assert_true(told < 2 * p);
    for (int it = 0; it < 20; ++it) /* and stays there */
        run_iteration(h, quadratic_objective, &q);
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    assert_true(relative_error(mu, q.theta_star, d) < 1e-8);
    npgpe_destroy(h);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reuse_fits_a_quadratic_exactly_from_fewer_new_samples),
        cmocka_unit_test(test_noise_estimate_matches_the_known_noise_level),
        cmocka_unit_test(test_sigma_never_falls_below_its_noise_bound),
        cmocka_unit_test(test_recommended_handle_converges_on_a_quadratic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
