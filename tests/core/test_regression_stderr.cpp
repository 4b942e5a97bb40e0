// The regression estimator's standard errors (from its residuals) against the
// empirical spread of its estimates over repeated independent batches of a
// noisy quadratic, whose exact gradient and Hessian the test knows.
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "core/gaussian.hpp"
#include "core/noise_estimate.hpp"
#include "core/regression_estimator.hpp"
#include "core/sample_ring.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
#include "../test_main.h"
}

using Eigen::MatrixXd;
using Eigen::VectorXd;

// J(theta) = 3 - theta_0^2 - 0.5 theta_0 theta_1 - 2 theta_1^2 plus N(0, 0.5^2).
// K = 400 batches of n = 40 samples (p = 6): the sd of K estimates has a
// relative standard error of 1/sqrt(2K) = 3.5 %, the mean of K reported
// standard errors far less; the test allows 5 x 3.5 % for their ratio, and 5
// standard errors for each mean estimate against the exact derivative.
static void test_standard_errors_match_the_spread_over_repeated_batches(void **state)
{
    (void)state;
    const int d = 2, n = 40, K = 400;
    const double noise = 0.5, mu0[2] = {0.4, -0.3}, sigma0[2] = {0.5, 0.8};
    libnpgpe::Gaussian dist(mu0, sigma0, d);
    libnpgpe::RegressionEstimator est(d);
    std::mt19937 rng(2024);
    std::normal_distribution<double> normal(0.0, 1.0);
    VectorXd z(d), g(d), gse(d), sum_g = VectorXd::Zero(d), sum_g2 = VectorXd::Zero(d), sum_gse = VectorXd::Zero(d);
    MatrixXd H(d, d), hse(d, d), sum_h = MatrixXd::Zero(d, d), sum_h2 = MatrixXd::Zero(d, d),
        sum_hse = MatrixXd::Zero(d, d);
    for (int k = 0; k < K; ++k) {
        est.reset();
        for (int s = 0; s < n; ++s) {
            for (int i = 0; i < d; ++i)
                z[i] = normal(rng);
            const double t0 = mu0[0] + sigma0[0] * z[0], t1 = mu0[1] + sigma0[1] * z[1];
            est.add(z, 1.0, 3.0 - t0 * t0 - 0.5 * t0 * t1 - 2.0 * t1 * t1 + noise * normal(rng));
        }
        double c = 0.0;
        assert_true(est.estimate(dist, g, H, c) == libnpgpe::RegressionEstimator::Fit::ok);
        assert_int_equal(est.exponent(), 0);
        est.standard_errors(dist, gse, hse);
        sum_g += g;
        sum_g2 += g.cwiseAbs2();
        sum_gse += gse;
        sum_h += H;
        sum_h2 += H.cwiseAbs2();
        sum_hse += hse;
    }
    const VectorXd g_exact = (VectorXd(2) << -2.0 * mu0[0] - 0.5 * mu0[1], -0.5 * mu0[0] - 4.0 * mu0[1]).finished();
    const MatrixXd H_exact = (MatrixXd(2, 2) << -2.0, -0.5, -0.5, -4.0).finished();
    const double tol = 5.0 / std::sqrt(2.0 * K);
    for (int i = 0; i < d; ++i) {
        const double mean = sum_g[i] / K, spread = std::sqrt(sum_g2[i] / K - mean * mean);
        assert_true(std::fabs(sum_gse[i] / K / spread - 1.0) < tol);
        assert_true(std::fabs(mean - g_exact[i]) < 5.0 * spread / std::sqrt(double(K)));
        for (int j = 0; j < d; ++j) {
            const double hm = sum_h(i, j) / K, hs = std::sqrt(sum_h2(i, j) / K - hm * hm);
            assert_true(std::fabs(sum_hse(i, j) / K / hs - 1.0) < tol);
            assert_true(std::fabs(hm - H_exact(i, j)) < 5.0 * hs / std::sqrt(double(K)));
        }
    }
}

// A ring sample that is the mean of m evaluations, against the m
// evaluations themselves as ring samples. Least squares with m copies of a
// point has the normal equations of one point of weight m at their mean, and
// a residual sum of squares larger by the copies' spread about their mean:
// under pure noise the two fits must agree. With exact returns a repeat
// weighs 1: the fit is that of the point taken once.
static void test_a_mean_of_repeats_weighs_as_its_evaluations(void **state)
{
    (void)state;
    const int d = 2, n = 12, m = 5;
    const double mu0[2] = {0.4, -0.3}, sigma0[2] = {0.5, 0.8}, far = 1e9;
    libnpgpe::Gaussian dist(mu0, sigma0, d);
    libnpgpe::SampleRing each(d, 64), means(d, 64), once(d, 64);
    std::mt19937 rng(77);
    std::normal_distribution<double> normal(0.0, 1.0);
    VectorXd theta(d);
    auto J = [](const VectorXd &t) { return 3.0 - t[0] * t[0] - 0.5 * t[0] * t[1] - 2.0 * t[1] * t[1]; };
    for (int s = 0; s < n; ++s) {
        for (int i = 0; i < d; ++i)
            theta[i] = mu0[i] + sigma0[i] * normal(rng);
        const double r = J(theta) + 0.5 * normal(rng);
        each.push(theta, r);
        means.push(theta, r);
        once.push(theta, r);
    }
    double within = 0.0; // the repeats' squared deviations from their means
    for (int c = 0; c < 2; ++c) {
        theta << mu0[0] + 0.3 * (c + 1), mu0[1] - 0.2 * (c + 1);
        double r[m], mean = 0.0;
        for (int k = 0; k < m; ++k) {
            r[k] = J(theta) + 0.5 * normal(rng);
            each.push(theta, r[k]);
            mean += r[k] / m;
        }
        for (int k = 0; k < m; ++k)
            within += (r[k] - mean) * (r[k] - mean);
        means.push(theta, mean, m);
        once.push(theta, mean);
    }
    struct Fit {
        VectorXd g = VectorXd(2);
        MatrixXd H = MatrixXd(2, 2);
        double rss = 0.0;
    };
    auto fit = [&](const libnpgpe::SampleRing &ring, libnpgpe::RepeatWeight w) {
        libnpgpe::RegressionEstimator est(d);
        est.set_repeat_weight(w);
        est.refit_from(ring, dist, far);
        Fit f;
        double c = 0.0;
        assert_true(est.estimate(dist, f.g, f.H, c) == libnpgpe::RegressionEstimator::Fit::ok);
        est.residuals_from(ring, dist);
        f.rss = est.noise_sd() * est.noise_sd() * double(est.residual_dof());
        return f;
    };
    auto same = [](const Fit &a, const Fit &b) {
        for (int i = 0; i < 2; ++i) {
            assert_true(std::fabs(a.g[i] - b.g[i]) <= 1e-10 * (1.0 + std::fabs(a.g[i])));
            for (int j = 0; j < 2; ++j)
                assert_true(std::fabs(a.H(i, j) - b.H(i, j)) <= 1e-10 * (1.0 + std::fabs(a.H(i, j))));
        }
    };
    const libnpgpe::RepeatWeight noise_alone{0.25, 0.0};
    const Fit copies = fit(each, noise_alone), weighted = fit(means, noise_alone);
    same(copies, weighted);
    assert_true(std::fabs(copies.rss - (weighted.rss + within)) <= 1e-10 * copies.rss);
    same(fit(means, libnpgpe::RepeatWeight{}), fit(once, libnpgpe::RepeatWeight{}));
    // Misfit, which repeats do not average: a mean of m weighs
    // (s^2 + e^2) / (s^2 / m + e^2); here the noise estimate's replicates
    // measured s = 1 (4 over 4 dof) and its fits' residuals 2, so e^2 = 3.
    libnpgpe::NoiseEstimate noise;
    assert_true(noise.repeat_weight().of(m) == 1.0); // nothing measured yet
    noise.observe_residuals(2.0, 10);
    assert_true(noise.repeat_weight().of(m) == 1.0); // residuals alone may be misfit
    noise.observe_replicates(4.0, 5);
    assert_true(std::fabs(noise.repeat_weight().of(m) - 4.0 / (1.0 / m + 3.0)) <= 1e-15);
    assert_true(noise.repeat_weight().of(1) == 1.0);
}

// Variances at or beyond the double range (returns near its end): the weight
// stays the ratio's limit, m for noise alone and 1 for misfit alone, finite
// and within [1, m] (it scales the fit's sums, where a NaN or infinite
// weight broke the scaling of the returns).
static void test_the_weight_of_a_repeat_stays_finite_for_infinite_variances(void **state)
{
    (void)state;
    const double inf = INFINITY, big = 1e308;
    const std::size_t m = 8;
    assert_true((libnpgpe::RepeatWeight{inf, 0.0}.of(m) == 8.0));
    assert_true((libnpgpe::RepeatWeight{inf, 1.0}.of(m) == 8.0));
    assert_true((libnpgpe::RepeatWeight{1.0, inf}.of(m) == 1.0));
    assert_true((libnpgpe::RepeatWeight{inf, inf}.of(m) == 1.0));
    // noise + misfit overflows: (1 + r) / (1/m + r), r = 1
    assert_true((std::fabs(libnpgpe::RepeatWeight{big, big}.of(m) - 2.0 / (1.0 / 8.0 + 1.0)) <= 1e-15));
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_standard_errors_match_the_spread_over_repeated_batches),
    cmocka_unit_test(test_a_mean_of_repeats_weighs_as_its_evaluations),
    cmocka_unit_test(test_the_weight_of_a_repeat_stays_finite_for_infinite_variances),
)
