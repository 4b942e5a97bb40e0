/* Theorem IV.4's sample count, against the formula evaluated by hand. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include <npgpe.h>

static void test_bound_matches_hand_computation(void **state)
{
    (void)state;
    /* d = 2, sigma = (0.5, 2), gamma = 0.9, T = 10, R in [1, 2], eps = 0.1, delta = 0.05:
     * ((1 - 0.9^10) / 0.1)^2 = 42.421977..., R^2 range 3,
     * sum_{i<=j} 1/(s_i^2 s_j^2) = 16 + 1 + 1/16 = 17.0625,
     * N = 42.421977 / (0.01 * 0.05) * 3 * 17.0625 = 4342949.94032345 */
    const double sigma[] = {0.5, 2.0};
    const double n = npgpe_hessian_sample_bound(2, sigma, 0.9, 10, 1.0, 2.0, 0.1, 0.05);
    assert_true(fabs(n - 4342949.9403234515) < 1e-6 * 4342949.94);
}

static void test_undiscounted_horizon(void **state)
{
    (void)state;
    /* gamma = 1: the discounted horizon is T = 10. d = 1, sigma = 0.01, R in [2, 3],
     * eps = 0.2, delta = 0.1: N = 100 / (0.04 * 0.1) * 5 * 1e8 = 1.25e13 */
    const double sigma[] = {0.01};
    const double n = npgpe_hessian_sample_bound(1, sigma, 1.0, 10, 2.0, 3.0, 0.2, 0.1);
    assert_true(fabs(n - 1.25e13) < 1e-9 * 1.25e13);
}

static void test_bound_rejects_outside_domain(void **state)
{
    (void)state;
    const double sigma[] = {1.0, 1.0}, bad_sigma[] = {1.0, -1.0};
    assert_true(isnan(npgpe_hessian_sample_bound(0, sigma, 0.9, 10, 1, 2, 0.1, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, NULL, 0.9, 10, 1, 2, 0.1, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, bad_sigma, 0.9, 10, 1, 2, 0.1, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 1.5, 10, 1, 2, 0.1, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 0.9, 0, 1, 2, 0.1, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 0.9, 10, 0, 2, 0.1, 0.1)));  /* r_min > 0 */
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 0.9, 10, 2, 1, 0.1, 0.1)));  /* r_max > r_min */
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 0.9, 10, 1, 2, 0.0, 0.1)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, 0.9, 10, 1, 2, 0.1, 1.0)));
    assert_true(isnan(npgpe_hessian_sample_bound(2, sigma, NAN, 10, 1, 2, 0.1, 0.1)));
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_bound_matches_hand_computation),
    cmocka_unit_test(test_undiscounted_horizon),
    cmocka_unit_test(test_bound_rejects_outside_domain),
)
