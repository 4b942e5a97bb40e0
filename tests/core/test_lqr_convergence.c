/* The scalar LQR of the paper (A = B = Q = R = 1, x0 = 10, 30 steps,
 * sigma = 0.01, mu0 = -0.1): N-PGPE with the optimal baselines converges to
 * within 0.01 of the optimum of the closed form. The optima are the checked
 * reference values -0.603732 (gamma = 0.95, the paper's rho*) and -0.615251
 * (gamma = 0.99). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include "helpers.h"

static double lqr95(const void *ctx, const double *theta) { (void)ctx; return lqr_return(*theta, 0.95); }
static double lqr99(const void *ctx, const double *theta) { (void)ctx; return lqr_return(*theta, 0.99); }

/* Iterations to |mu - theta*| < 0.01, or max_iter + 1 if never. */
static size_t iterations_to_converge(objective f, double theta_star, size_t n_per_estimate, int antithetic,
                                     npgpe_baseline hess_baseline, uint64_t seed, size_t max_iter)
{
    const double mu0 = LQR_MU0;
    npgpe *h = lqr_newton_handle(2 * n_per_estimate, seed);
    assert_int_equal(npgpe_set_antithetic(h, antithetic), NPGPE_OK);
    assert_int_equal(npgpe_set_hessian_baseline(h, hess_baseline), NPGPE_OK);
    double mu = mu0;
    size_t it = 0;
    while (fabs(mu - theta_star) >= 0.01 && it <= max_iter) {
        assert_int_equal(run_batch(h, f, NULL, NULL, NULL), NPGPE_OK);
        npgpe_get_mean(h, &mu);
        ++it;
    }
    npgpe_destroy(h);
    return it;
}

static void test_newton_converges_gamma_095(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        const size_t it = iterations_to_converge(lqr95, -0.603732, 100, 0, NPGPE_BASELINE_OPTIMAL, seed, 300);
        assert_true(it <= 300);
    }
}

static void test_newton_converges_gamma_099(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        const size_t it = iterations_to_converge(lqr99, -0.615251, 100, 0, NPGPE_BASELINE_OPTIMAL, seed, 300);
        assert_true(it <= 300);
    }
}

/* Mirrored pairs cancel the odd term of R - b, so the Hessian's sign is right
 * from the start. With a large batch the estimate approaches the exact Newton
 * step, whose iterations from -0.1 are known: six (mu -= J'/J'' on the closed
 * form J(theta) = -x0^2 (1 + theta^2) sum_t (gamma (1 + theta)^2)^t, gamma = 0.95,
 * visits -0.1624, -0.2513, -0.3703, -0.5014, -0.5862, -0.6033). */
static void test_antithetic_newton_matches_exact_newton(void **state)
{
    (void)state;
    size_t total = 0;
    for (uint64_t seed = 1; seed <= 10; ++seed)
        total += iterations_to_converge(lqr95, -0.603732, 10000, 1, NPGPE_BASELINE_OPTIMAL, seed, 300);
    print_message("antithetic N-PGPE(b_H*), N = 10000: mean %.2f iterations (exact Newton: 6)\n", total / 10.0);
    assert_true(fabs(total / 10.0 - 6.0) <= 0.5);
}

/* With few samples the noise of the Hessian estimate still lets every run converge. */
static void test_antithetic_newton_converges_with_small_batches(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 20; ++seed)
        assert_true(iterations_to_converge(lqr95, -0.603732, 50, 1, NPGPE_BASELINE_OPTIMAL, seed, 300) <= 300);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_newton_converges_gamma_095),
    cmocka_unit_test(test_newton_converges_gamma_099),
    cmocka_unit_test(test_antithetic_newton_matches_exact_newton),
    cmocka_unit_test(test_antithetic_newton_converges_with_small_batches),
)
