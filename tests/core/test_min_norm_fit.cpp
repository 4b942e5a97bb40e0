// The least Frobenius norm fit from fewer samples than a quadratic has
// coefficients (core/min_norm_fit.hpp, through the regression estimator's
// ring) against truths computed apart: a full set recovers a quadratic's
// gradient and Hessian exactly; a separable quadratic sampled on the axes
// (BOBYQA's 2d + 1 initial points) gives its gradient and diagonal exactly
// and no off-diagonal; an isotropic quadratic is exact from d + 2 points;
// random points give the solution of the KKT system written out densely in
// the test and solved by complete orthogonal decomposition; and with a prior
// Hessian the fit changes it least, modulo a multiple of the identity. The
// solve divided over calls is bit for bit the undivided one.
#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "core/gaussian.hpp"
#include "core/min_norm_fit.hpp"
#include "core/regression_estimator.hpp"
#include "core/sample_ring.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// J(theta) = c + g^T (theta - mu) + 1/2 (theta - mu)^T H (theta - mu).
struct Quadratic {
    double c;
    VectorXd mu, g;
    MatrixXd H;
    double operator()(const VectorXd &theta) const
    {
        const VectorXd x = theta - mu;
        return c + g.dot(x) + 0.5 * x.dot(H * x);
    }
};

Quadratic random_quadratic(int d, std::mt19937 &rng)
{
    std::normal_distribution<double> normal(0.0, 1.0);
    Quadratic q{normal(rng), VectorXd(d), VectorXd(d), MatrixXd(d, d)};
    for (int i = 0; i < d; ++i) {
        q.mu[i] = normal(rng);
        q.g[i] = normal(rng);
        for (int j = 0; j <= i; ++j)
            q.H(i, j) = q.H(j, i) = normal(rng);
    }
    return q;
}

double max_abs(const MatrixXd &a) { return a.cwiseAbs().maxCoeff(); }

// The fit without a prior is c0 + b^T z + 1/2 z^T C0 z within tol.
void expect_model(libnpgpe::MinNormFit &fit, double c0, const VectorXd &b, const MatrixXd &C0, double tol)
{
    const Eigen::Index d = b.size();
    MatrixXd C(d, d);
    VectorXd g(d);
    double c = 0.0;
    assert_true(fit.solve(MatrixXd::Zero(d, d), c, g, C));
    assert_true(std::fabs(c - c0) < tol);
    assert_true(max_abs(g - b) < tol);
    assert_true(max_abs(C - C0) < tol);
}

// The estimator's fit from its samples is q, exactly but for rounding.
void expect_exact_fit(libnpgpe::RegressionEstimator &est, const libnpgpe::Gaussian &dist, const Quadratic &q)
{
    const Eigen::Index d = q.g.size();
    VectorXd g(d);
    MatrixXd H(d, d);
    double c = 0.0;
    assert_true(est.estimate(dist, g, H, c) == libnpgpe::RegressionEstimator::Fit::ok);
    const double s = std::ldexp(1.0, est.exponent());
    assert_true(max_abs(s * g - q.g) < 1e-9);
    assert_true(max_abs(s * H - q.H) < 1e-9);
    assert_true(std::fabs(c - q.c) < 1e-9);
}

} // namespace

// p = (d+1)(d+2)/2 random samples: the least-squares fit is exact.
static void test_full_set_recovers_gradient_and_hessian(void **state)
{
    (void)state;
    const int d = 4;
    std::mt19937 rng(7);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Quadratic q = random_quadratic(d, rng);
    const VectorXd sigma = VectorXd::LinSpaced(d, 0.5, 2.0);
    libnpgpe::Gaussian dist(q.mu.data(), sigma.data(), d);
    const std::size_t p = libnpgpe::RegressionEstimator::coefficients(d);
    libnpgpe::SampleRing ring(d, p);
    for (std::size_t k = 0; k < p; ++k) {
        VectorXd theta(d);
        for (int i = 0; i < d; ++i)
            theta[i] = q.mu[i] + sigma[i] * normal(rng);
        ring.push(theta, q(theta));
    }
    libnpgpe::RegressionEstimator est(d);
    assert_int_equal(est.refit_from(ring, dist, 1e9), p);
    expect_exact_fit(est, dist, q);
}

// J = c + b^T z + 1/2 sum a_i z_i^2 at z = 0, +-h e_i: every interpolant has
// the gradient b and the diagonal a (second differences along the axes);
// the off-diagonal entries are free, and least norm sets them to zero.
static void test_separable_quadratic_on_the_axes(void **state)
{
    (void)state;
    const int d = 5;
    const double h = 1.5;
    const VectorXd b = VectorXd::LinSpaced(d, -1.0, 2.0), a = VectorXd::LinSpaced(d, -3.0, 0.5);
    const double c0 = 0.25;
    libnpgpe::MinNormFit fit(d, 2 * d + 1);
    auto f = [&](const VectorXd &z) { return c0 + b.dot(z) + 0.5 * (a.array() * z.array().square()).sum(); };
    const VectorXd zero = VectorXd::Zero(d);
    fit.add(zero, f(zero));
    for (int i = 0; i < d; ++i)
        for (double sgn : {1.0, -1.0}) {
            const VectorXd z = sgn * h * VectorXd::Unit(d, i);
            fit.add(z, f(z));
        }
    expect_model(fit, c0, b, MatrixXd(a.asDiagonal()), 1e-12);
}

// The KKT system of min ||D||_F, C = C0 + alpha I + D, s.t. q(z_k) = r_k,
// in the unknowns x = (c, b, alpha, the d(d+1)/2 entries of D's upper
// triangle), written densely: minimize sum_i D_ii^2 + 2 sum_{i<j} D_ij^2
// (x^T W x) subject to M x = r - 1/2 z^T C0 z, through
// [2W M^T; M 0] [x; -lambda] = [0; rhs] solved by complete orthogonal
// decomposition of the full matrix.
static MatrixXd dense_least_change(const MatrixXd &Z, const VectorXd &r, const MatrixXd &C0, VectorXd &lin)
{
    const int d = static_cast<int>(Z.rows()), n = static_cast<int>(Z.cols());
    const int p = (d + 1) * (d + 2) / 2 + 1; // with alpha
    MatrixXd M(n, p);
    VectorXd w = VectorXd::Zero(p), rhs(n);
    for (int k = 0; k < n; ++k) {
        const VectorXd z = Z.col(k);
        M(k, 0) = 1.0;
        M.row(k).segment(1, d) = z.transpose();
        M(k, d + 1) = 0.5 * z.squaredNorm();
        int col = d + 2;
        for (int i = 0; i < d; ++i)
            for (int j = i; j < d; ++j, ++col)
                M(k, col) = i == j ? 0.5 * z[i] * z[i] : z[i] * z[j];
        rhs[k] = r[k] - 0.5 * z.dot(C0 * z);
    }
    int col = d + 2;
    for (int i = 0; i < d; ++i)
        for (int j = i; j < d; ++j, ++col)
            w[col] = i == j ? 1.0 : 2.0;
    MatrixXd K = MatrixXd::Zero(p + n, p + n);
    K.topLeftCorner(p, p) = 2.0 * MatrixXd(w.asDiagonal());
    K.topRightCorner(p, n) = M.transpose();
    K.bottomLeftCorner(n, p) = M;
    VectorXd y = VectorXd::Zero(p + n);
    y.tail(n) = rhs;
    const VectorXd x = K.completeOrthogonalDecomposition().solve(y).head(p);
    lin = x.head(d + 1);
    MatrixXd C = C0 + x[d + 1] * MatrixXd::Identity(d, d);
    col = d + 2;
    for (int i = 0; i < d; ++i)
        for (int j = i; j < d; ++j, ++col) {
            C(i, j) += x[col];
            if (i != j)
                C(j, i) += x[col];
        }
    return C;
}

static void check_against_dense(int d, int n, bool prior)
{
    std::mt19937 rng(11 + d * 100 + n);
    std::normal_distribution<double> normal(0.0, 1.0);
    MatrixXd Z(d, n);
    VectorXd r(n);
    for (int k = 0; k < n; ++k) {
        for (int i = 0; i < d; ++i)
            Z(i, k) = normal(rng);
        r[k] = normal(rng);
    }
    MatrixXd C0 = MatrixXd::Zero(d, d);
    if (prior)
        C0 = random_quadratic(d, rng).H;
    libnpgpe::MinNormFit fit(d, n);
    for (int k = 0; k < n; ++k)
        fit.add(Z.col(k), r[k]);
    MatrixXd C(d, d);
    VectorXd g(d), lin(d + 1);
    double c = 0.0;
    assert_true(fit.solve(C0, c, g, C));
    const MatrixXd C_dense = dense_least_change(Z, r, C0, lin);
    assert_true(max_abs(C - C_dense) < 1e-8);
    assert_true(max_abs(g - lin.tail(d)) < 1e-8);
    assert_true(std::fabs(c - lin[0]) < 1e-8);
    for (int k = 0; k < n; ++k) // and it interpolates
        assert_true(std::fabs(c + g.dot(Z.col(k)) + 0.5 * Z.col(k).dot(C * Z.col(k)) - r[k]) < 1e-8);
    // Divided over calls of one multiply-add (one piece each): the same bits,
    // after at least one call per point and per column of the solves.
    libnpgpe::MinNormFit part(d, n);
    for (int k = 0; k < n; ++k)
        part.add(Z.col(k), r[k]);
    part.begin(C0);
    int calls = 1;
    for (libnpgpe::WorkBudget b = libnpgpe::WorkBudget::of(1.0); part.advance(b) == libnpgpe::Progress::running;
         b = libnpgpe::WorkBudget::of(1.0))
        ++calls;
    assert_true(calls >= n + d + 3);
    MatrixXd C2(d, d);
    VectorXd g2(d);
    double c2 = 0.0;
    assert_true(part.result(c2, g2, C2));
    assert_true(c2 == c);
    assert_memory_equal(g2.data(), g.data(), sizeof(double) * d);
    assert_memory_equal(C2.data(), C.data(), sizeof(double) * d * d);
}

static void test_random_points_match_the_dense_kkt_solution(void **state)
{
    (void)state;
    check_against_dense(3, 7, false);
    check_against_dense(4, 12, false);
    check_against_dense(6, 20, false);
}

static void test_prior_hessian_changes_least(void **state)
{
    (void)state;
    check_against_dense(3, 8, true);
    check_against_dense(5, 15, true);
}

// J = c + b^T z + a/2 |z|^2 from d + 2 random points: exact.
static void test_isotropic_quadratic_from_d_plus_2_points(void **state)
{
    (void)state;
    const int d = 6;
    std::mt19937 rng(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    const VectorXd b = VectorXd::LinSpaced(d, 1.0, -2.0);
    const double a = -1.75, c0 = 3.0;
    libnpgpe::MinNormFit fit(d, d + 2);
    for (int k = 0; k < d + 2; ++k) {
        VectorXd z(d);
        for (int i = 0; i < d; ++i)
            z[i] = normal(rng);
        fit.add(z, c0 + b.dot(z) + 0.5 * a * z.squaredNorm());
    }
    expect_model(fit, c0, b, a * MatrixXd::Identity(d, d), 1e-10);
}

// Fewer than d + 2 points, or d + 2 points on a line, are refused.
static void test_too_few_or_degenerate_points_are_refused(void **state)
{
    (void)state;
    const int d = 3;
    libnpgpe::MinNormFit fit(d, 9);
    MatrixXd C(d, d);
    VectorXd g(d);
    double c = 0.0;
    for (int k = 0; k < d + 1; ++k)
        fit.add(VectorXd::Constant(d, k), 1.0 * k);
    assert_false(fit.solve(MatrixXd::Zero(d, d), c, g, C));
    fit.add(VectorXd::Constant(d, 7.0), 7.0); // d + 2 points, all on one line
    assert_false(fit.solve(MatrixXd::Zero(d, d), c, g, C));
}

// The fit's extent under set_nearest(n): the samples within the radius, or
// the n nearest where they reach farther, but never beyond max_reach radii.
// Samples at known standardized distances 0.5, 1, ..., 0.5 p from the mean
// (random directions, unequal sigmas) of a quadratic J: within the radius
// 2.9 lie 5; the p = 10 nearest reach 5 < 2 * 2.9, so that refit takes
// exactly p and recovers J; the p + 4 nearest would reach 7 > 5.8: it stops
// at 5.8.
static void test_nearest_samples_reach_beyond_the_radius(void **state)
{
    (void)state;
    const int d = 3;
    std::mt19937 rng(11);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Quadratic q = random_quadratic(d, rng);
    const VectorXd sigma = VectorXd::LinSpaced(d, 0.5, 2.0);
    libnpgpe::Gaussian dist(q.mu.data(), sigma.data(), d);
    const std::size_t p = libnpgpe::RegressionEstimator::coefficients(d); // 10
    const std::size_t count = p + 6;
    libnpgpe::SampleRing ring(d, count);
    for (std::size_t k = count; k >= 1; --k) { // farthest first, so that the ring's order is not the distances'
        VectorXd u(d);
        for (int i = 0; i < d; ++i)
            u[i] = normal(rng);
        const VectorXd theta = q.mu + sigma.cwiseProduct(0.5 * double(k) * u.normalized());
        ring.push(theta, q(theta));
    }
    assert_true(std::fabs(ring.reach(q.mu, sigma, 4) - 2.0) < 1e-12);
    assert_true(std::fabs(ring.reach(q.mu, sigma, p) - 0.5 * double(p)) < 1e-12);
    assert_true(std::fabs(ring.reach(q.mu, sigma, 10 * count) - 0.5 * double(count)) < 1e-12);
    assert_true(ring.reach(q.mu, sigma, 0) == 0.0);

    const double radius = 2.9;
    libnpgpe::RegressionEstimator est(d);
    assert_int_equal(est.refit_from(ring, dist, radius), 5); // 0.5 .. 2.5
    est.set_nearest(2);
    assert_int_equal(est.refit_from(ring, dist, radius), 5); // the radius reaches farther
    est.set_nearest(p);
    assert_int_equal(est.refit_from(ring, dist, radius), p); // 0.5 .. 5
    expect_exact_fit(est, dist, q);
    est.set_nearest(p + 4); // the 14th nearest lies at 7, beyond 2 radii: 0.5 .. 5.5
    assert_int_equal(est.refit_from(ring, dist, radius), 11);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_set_recovers_gradient_and_hessian),
        cmocka_unit_test(test_nearest_samples_reach_beyond_the_radius),
        cmocka_unit_test(test_separable_quadratic_on_the_axes),
        cmocka_unit_test(test_random_points_match_the_dense_kkt_solution),
        cmocka_unit_test(test_prior_hessian_changes_least),
        cmocka_unit_test(test_isotropic_quadratic_from_d_plus_2_points),
        cmocka_unit_test(test_too_few_or_degenerate_points_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
