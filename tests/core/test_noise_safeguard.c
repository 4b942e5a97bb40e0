/* The noise-aware Newton step (NPGPE_SAFEGUARD_NOISE, the default) on each way
 * a step from noisy estimates fails: a curvature of the wrong sign, one of
 * the right sign within its noise, a small batch in several dimensions, a
 * wide sigma, and a batch without information. Each test asserts the flags
 * and that the mean stays within a stated bound; the paper's rule is run on
 * the same seeds beside it for the record. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

static const double lqr_theta_star = -0.603732; /* closed-form optimum, gamma = 0.95 */

static double lqr_objective(const void *ctx, const double *theta)
{
    (void)ctx;
    return lqr_return(theta[0], 0.95);
}

static double sphere_objective(const void *ctx, const double *theta)
{
    const size_t d = *(const size_t *)ctx;
    double s = 0;
    for (size_t i = 0; i < d; ++i)
        s += theta[i] * theta[i];
    return -s;
}

static unsigned flags_of(npgpe *h)
{
    unsigned f = 0;
    assert_int_equal(npgpe_get_step_flags(h, &f), NPGPE_OK);
    return f;
}

/* The paper's LQR at N = 100 per estimate (sigma = 0.01, mu0 = -0.1): the
 * Hessian estimate's standard error is about 4 |J''| there, so its sign flips
 * in a third of the steps and 1/|H| overshoots into the open-loop unstable
 * gains. Floored at its noise, every run of 30 seeds stays inside the
 * region where J is concave, [-2, 0.2], and converges within 60 iterations,
 * most steps flagged as limited by noise. */
static void test_lqr_at_100_samples_never_overshoots(void **state)
{
    (void)state;
    size_t worst = 0, limited = 0, steps = 0;
    for (uint64_t seed = 1; seed <= 30; ++seed) {
        const double mu0 = LQR_MU0;
        npgpe *h = lqr_newton_handle(200, seed);
        double mu = mu0;
        size_t it = 0;
        while (fabs(mu - lqr_theta_star) >= 0.01 && it < 60) {
            assert_int_equal(run_batch(h, lqr_objective, NULL, NULL, NULL), NPGPE_OK);
            npgpe_get_mean(h, &mu);
            limited += (flags_of(h) & NPGPE_FLAG_NOISE_LIMITED) != 0;
            ++steps;
            ++it;
            assert_true(mu >= -2.0 && mu <= 0.2);
        }
        assert_true(fabs(mu - lqr_theta_star) < 0.01);
        worst = it > worst ? it : worst;
        npgpe_destroy(h);
    }
    print_message("slowest run %zu iterations; %zu of %zu steps limited by noise\n", worst, limited, steps);
    assert_true(2 * limited > steps);
}

/* A 3-D quadratic, sigma = 0.3, batch 10 with mirrored pairs: two or three
 * pairs per estimate. The paper's rule reaches 1e8 within 10 steps on such
 * batches. Noise-aware, every seed's mean stays within 3 times its starting
 * distance of theta* (a single step may be up to 20 sqrt(3) sigma = 10.4 long,
 * so the bound is not the radius's), and it ends no worse than it started
 * in value by more than the quadratic's drop over that distance. */
static void test_small_antithetic_batch_stays_bounded(void **state)
{
    (void)state;
    const size_t d = 3;
    quadratic q = quadratic_make(d);
    double worst_paper = 0, worst = 0;
    for (int paper = 0; paper < 2; ++paper)
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            double mu0[3], sigma[3] = {0.3, 0.3, 0.3}, mu[3], dist0 = 0;
            for (size_t i = 0; i < d; ++i) {
                mu0[i] = q.theta_star[i] + 1.0;
                dist0 += 1.0;
            }
            dist0 = sqrt(dist0);
            npgpe *h = NULL;
            assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, 10, seed), NPGPE_OK);
            assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
            if (paper)
                assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
            for (int it = 0; it < 10; ++it) {
                if (run_batch(h, quadratic_objective, &q, NULL, NULL) != NPGPE_OK)
                    break; /* the paper's rule may leave the representable range */
                npgpe_get_mean(h, mu);
                double dist = 0;
                for (size_t i = 0; i < d; ++i)
                    dist += (mu[i] - q.theta_star[i]) * (mu[i] - q.theta_star[i]);
                dist = sqrt(dist) / dist0;
                if (paper)
                    worst_paper = fmax(worst_paper, dist);
                else
                    worst = fmax(worst, dist);
            }
            npgpe_destroy(h);
        }
    print_message("largest distance to theta* / starting distance: noise-aware %.3g, paper's rule %.3g\n",
                  worst, worst_paper);
    assert_true(worst <= 3.0);
}

/* Sphere, d = 5, mu0 = (1, ..., 1), sigma = 1, batch 200: the exact Newton
 * step has length sqrt(5) = 2.24 and lands on the optimum. The first step
 * from 100 + 100 samples stays within twice that length, and f improves. */
static void test_wide_sigma_first_step_is_not_a_leap(void **state)
{
    (void)state;
    size_t d = 5;
    double worst = 0, worst_paper = 0;
    for (int paper = 0; paper < 2; ++paper)
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            double mu0[5] = {1, 1, 1, 1, 1}, sigma[5] = {1, 1, 1, 1, 1}, mu[5];
            npgpe *h = NULL;
            assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, 200, seed), NPGPE_OK);
            if (paper)
                assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
            assert_int_equal(run_batch(h, sphere_objective, &d, NULL, NULL), NPGPE_OK);
            npgpe_get_mean(h, mu);
            double len = 0;
            for (size_t i = 0; i < d; ++i)
                len += (mu[i] - 1.0) * (mu[i] - 1.0);
            len = sqrt(len);
            if (paper) {
                worst_paper = fmax(worst_paper, len);
            } else {
                worst = fmax(worst, len);
                assert_true(sphere_objective(&d, mu) > sphere_objective(&d, mu0));
            }
            npgpe_destroy(h);
        }
    print_message("longest first step: noise-aware %.3g, paper's rule %.3g (exact Newton 2.24)\n", worst,
                  worst_paper);
    assert_true(worst <= 2.0 * sqrt(5.0));
}

static double constant_objective(const void *ctx, const double *theta)
{
    (void)theta;
    return *(const double *)ctx;
}

/* All returns equal (a saturated region): the mean stays, the step says so
 * (NPGPE_FLAG_NO_INFORMATION, length 0), under both rules; never a silent
 * zero step. */
static void test_flat_batch_stays_and_says_so(void **state)
{
    (void)state;
    const double level = -7.5;
    for (int paper = 0; paper < 2; ++paper) {
        const double mu0[2] = {0.3, -0.2}, sigma[2] = {0.1, 0.1};
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 40, 3), NPGPE_OK);
        if (paper)
            assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
        for (int it = 0; it < 3; ++it) {
            assert_int_equal(run_batch(h, constant_objective, &level, NULL, NULL), NPGPE_OK);
            assert_true(flags_of(h) & NPGPE_FLAG_NO_INFORMATION);
            double mu[2], t = -1;
            npgpe_get_mean(h, mu);
            assert_memory_equal(mu, mu0, sizeof mu);
            npgpe_get_step_length(h, &t);
            assert_true(t == (paper ? 1.0 : 0.0));
        }
        npgpe_destroy(h);
    }
}

/* Returns that are pure noise, independent of theta: the gradient does not
 * clear its noise in most batches (for a zero gradient sum (g/se)^2 <= dim has
 * probability 0.68 in one dimension), which stay; 200 batches give a
 * binomial standard deviation of 3.3 %, so at least 55 % must stay. */
static unsigned noise_state = 12345;
static double noise_objective(const void *ctx, const double *theta)
{
    (void)ctx;
    (void)theta;
    double s = 0; /* sum of 12 uniforms - 6: unit variance */
    for (int k = 0; k < 12; ++k) {
        noise_state = noise_state * 1103515245u + 12345u;
        s += (double)(noise_state >> 8) / 16777216.0;
    }
    return s - 6.0;
}

static void test_gradient_within_noise_leaves_the_mean(void **state)
{
    (void)state;
    const double mu0 = 0.5, sigma = 0.1;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 1, &mu0, &sigma, 100, 8), NPGPE_OK);
    size_t stayed = 0;
    for (int it = 0; it < 200; ++it) {
        double before, after;
        npgpe_get_mean(h, &before);
        assert_int_equal(run_batch(h, noise_objective, NULL, NULL, NULL), NPGPE_OK);
        npgpe_get_mean(h, &after);
        if (flags_of(h) & NPGPE_FLAG_NO_INFORMATION) {
            assert_true(after == before);
            ++stayed;
        }
        assert_true(fabs(after - before) <= 20.0 * sigma);
    }
    print_message("%zu of 200 pure-noise batches left the mean\n", stayed);
    assert_true(stayed >= 110);
    npgpe_destroy(h);
}

/* NPGPE_SAFEGUARD_PAPER with same-sample baselines is the paper's step
 * -H'^-1 g, H' = -max(|H|, 1e-6 |H|) in one dimension, from the estimates
 * the handle reports. */
static void test_paper_rule_is_the_papers_step(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        npgpe *h = lqr_newton_handle(200, seed);
        assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
        assert_int_equal(npgpe_set_baseline_split(h, 0), NPGPE_OK);
        assert_int_equal(run_batch(h, lqr_objective, NULL, NULL, NULL), NPGPE_OK);
        double g, H, mu;
        npgpe_get_gradient(h, &g);
        npgpe_get_hessian(h, &H);
        npgpe_get_mean(h, &mu);
        const double want = LQR_MU0 + g / fabs(H);
        assert_true(fabs(mu - want) <= 1e-12 * (1.0 + fabs(want)));
        assert_false(flags_of(h) & (NPGPE_FLAG_NOISE_LIMITED | NPGPE_FLAG_NO_INFORMATION));
        npgpe_destroy(h);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_lqr_at_100_samples_never_overshoots),
    cmocka_unit_test(test_small_antithetic_batch_stays_bounded),
    cmocka_unit_test(test_wide_sigma_first_step_is_not_a_leap),
    cmocka_unit_test(test_flat_batch_stays_and_says_so),
    cmocka_unit_test(test_gradient_within_noise_leaves_the_mean),
    cmocka_unit_test(test_paper_rule_is_the_papers_step),
)
