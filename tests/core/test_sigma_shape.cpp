// Sigma shaped by the Hessian's diagonal (SigmaAdaptation::shape), against
// values worked out by hand: each sigma_i whose curvature is known moves by
// (g / (|H_ii| sigma_i^2))^(1/4), g the geometric mean of |H_jj| sigma_j^2,
// within [1/2, 2]; then the geometric mean of sigma / sigma0 is brought down
// to at most 1; then each sigma_i is kept within [1e-3, 100] sigma0_i and its
// noise floor. Repeated, it converges to sigma_i proportional to |H_ii|^(-1/2).
// And the noise floor itself (SigmaAdaptation::noise_floor), the width at
// which the curvature signal equals the noise: of a sample, 1/2 |H| sigma^2 =
// s; of an antithetic pair's sum, |H| sigma^2 = sqrt(2) s.
#include <cmath>

#include <Eigen/Core>

#include "core/sigma_adaptation.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using libnpgpe::SigmaAdaptation;

namespace {

constexpr double abs_lo = 1e-50, abs_hi = 1e50;

void shape(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &se, const Eigen::VectorXd &sigma0,
           Eigen::VectorXd &sigma, const Eigen::VectorXd *floor = nullptr)
{
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sigma.size());
    SigmaAdaptation::shape(hess, se, sigma0, floor ? *floor : zero, abs_lo, abs_hi, sigma);
}

void assert_close(double got, double want)
{
    if (!(std::fabs(got - want) <= 1e-12 * std::fabs(want)))
        fail_msg("got %.17g, want %.17g", got, want);
}

// H = diag(1, 100), sigma = sigma0 = 1: |H_ii| sigma_i^2 = (1, 100), g = 10,
// factors 10^(1/4) and 10^(-1/4), whose product is 1: the geometric mean
// stays 1 and nothing is scaled.
void test_one_step_moves_half_way_to_the_inverse_square_root_shape(void **)
{
    Eigen::MatrixXd hess = Eigen::Vector2d(1.0, 100.0).asDiagonal();
    hess(0, 1) = hess(1, 0) = 7.0; // off the diagonal: not used
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(2, 2);
    const Eigen::VectorXd sigma0 = Eigen::Vector2d(1.0, 1.0);
    Eigen::VectorXd sigma = sigma0;
    shape(hess, se, sigma0, sigma);
    assert_close(sigma[0], std::pow(10.0, 0.25));
    assert_close(sigma[1], std::pow(10.0, -0.25));
    // The signs of the curvatures do not matter, nor their common scale.
    Eigen::VectorXd again = sigma0;
    shape(-1e-6 * hess, se, sigma0, again);
    assert_close(again[0], sigma[0]);
    assert_close(again[1], sigma[1]);
}

// Repeated, the ratio sigma_0 / sigma_1 goes to sqrt(H_11 / H_00) = 10 (the
// log of the ratio halves its distance to log 10 each time).
void test_repeated_steps_converge_to_equal_curvature_signals(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector2d(-1.0, -100.0).asDiagonal();
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(2, 2);
    const Eigen::VectorXd sigma0 = Eigen::Vector2d(0.5, 0.5);
    Eigen::VectorXd sigma = sigma0;
    for (int k = 0; k < 60; ++k) // the error of the log ratio, log 10 at first, is 2^-60 of it after
        shape(hess, se, sigma0, sigma);
    assert_close(sigma[0] / sigma[1], 10.0);
    assert_close(std::sqrt(sigma[0] * sigma[1]), 0.5); // the geometric mean is sigma0's
}

// A factor is clamped to [1/2, 2]: H = diag(1, 1e8) asks for 10^(+-2).
void test_a_step_changes_sigma_by_at_most_a_factor_two(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector2d(1.0, 1e8).asDiagonal();
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(2, 2);
    const Eigen::VectorXd sigma0 = Eigen::Vector2d(1.0, 1.0);
    Eigen::VectorXd sigma = sigma0;
    shape(hess, se, sigma0, sigma);
    assert_close(sigma[0], 2.0);
    assert_close(sigma[1], 0.5);
}

// Only curvatures clear of twice their standard error count: with H_22
// within its error and H_33 = 0, g is taken over the first two alone and the
// last two sigma_i keep their values (but for the common scaling, here none:
// the product of the factors is 1).
void test_unknown_curvatures_leave_their_sigma_alone(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector4d(4.0, 64.0, 3.0, 0.0).asDiagonal();
    const Eigen::MatrixXd se = Eigen::Vector4d(1.0, 1.0, 2.0, 0.0).asDiagonal();
    const Eigen::VectorXd sigma0 = Eigen::Vector4d(1.0, 1.0, 1.0, 1.0);
    Eigen::VectorXd sigma = sigma0;
    shape(hess, se, sigma0, sigma);
    // g = sqrt(4 * 64) = 16: factors (16/4)^(1/4) = sqrt 2 and (16/64)^(1/4) = 1/sqrt 2.
    assert_close(sigma[0], std::sqrt(2.0));
    assert_close(sigma[1], 1.0 / std::sqrt(2.0));
    assert_close(sigma[2], 1.0);
    assert_close(sigma[3], 1.0);

    // One known curvature has nothing to be compared with: no change.
    const Eigen::MatrixXd one = Eigen::Vector2d(5.0, 0.1).asDiagonal();
    const Eigen::MatrixXd one_se = Eigen::Vector2d(0.0, 1.0).asDiagonal();
    Eigen::VectorXd s2 = Eigen::Vector2d(0.3, 0.7);
    shape(one, one_se, Eigen::Vector2d(1.0, 1.0), s2);
    assert_close(s2[0], 0.3);
    assert_close(s2[1], 0.7);
    // Unknown standard errors (+inf) make a curvature unknown too.
    const Eigen::MatrixXd inf_se = Eigen::MatrixXd::Constant(2, 2, INFINITY);
    shape(Eigen::Vector2d(1.0, 100.0).asDiagonal(), inf_se, Eigen::Vector2d(1.0, 1.0), s2);
    assert_close(s2[0], 0.3);
    assert_close(s2[1], 0.7);
}

// A sigma wider than sigma0 in geometric mean is scaled down to it as a
// whole: sigma = (4, 1) with equal curvature signals already
// (H = diag(1, 16)) has geometric mean 2 and becomes (2, 0.5).
void test_the_geometric_mean_never_exceeds_sigma0s(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector2d(1.0, 16.0).asDiagonal();
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(2, 2);
    const Eigen::VectorXd sigma0 = Eigen::Vector2d(1.0, 1.0);
    Eigen::VectorXd sigma = Eigen::Vector2d(4.0, 1.0);
    shape(hess, se, sigma0, sigma);
    assert_close(sigma[0], 2.0);
    assert_close(sigma[1], 0.5);
    // Narrower than sigma0 it is left as wide as it is.
    sigma = Eigen::Vector2d(0.04, 0.01);
    shape(hess, se, sigma0, sigma);
    assert_close(sigma[0], 0.04);
    assert_close(sigma[1], 0.01);
}

// However lopsided the curvatures and however often shaped, every sigma_i
// stays within [1e-3, 100] sigma0_i and above its noise floor: sigma never
// diverges nor collapses through shaping.
void test_shaping_stays_within_its_bounds(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector3d(1e-30, 1.0, 1e30).asDiagonal();
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(3, 3);
    const Eigen::VectorXd sigma0 = Eigen::Vector3d(0.01, 0.02, 0.03);
    const Eigen::VectorXd floor = Eigen::Vector3d(0.0, 0.0, 0.003);
    Eigen::VectorXd sigma = sigma0;
    for (int k = 0; k < 200; ++k) {
        shape(hess, se, sigma0, sigma, &floor);
        for (int i = 0; i < 3; ++i) {
            assert_true(sigma[i] <= SigmaAdaptation::shape_hi * sigma0[i] * (1 + 1e-15));
            assert_true(sigma[i] >= SigmaAdaptation::lo * sigma0[i]);
            assert_true(sigma[i] >= floor[i]);
        }
    }
    assert_close(sigma[0], SigmaAdaptation::shape_hi * sigma0[0]); // the flat coordinate at its top
    assert_close(sigma[2], floor[2]);                               // the steep one at its noise floor
}

// |H| = (4, 0.5, 0), s = 0.02, sigma0 = 1. A sample's floor sqrt(2 s / |H|) is
// (0.1, sqrt(0.08), sigma0); a pair's, sqrt(sqrt(2) s / |H|), 2^(-1/4) of it;
// with s = 0 there is none.
void test_the_noise_floor_of_samples_and_of_pairs(void **)
{
    const Eigen::MatrixXd hess = Eigen::Vector3d(-4.0, 0.5, 0.0).asDiagonal();
    const Eigen::MatrixXd se = Eigen::MatrixXd::Zero(3, 3);
    Eigen::VectorXd factor(3), floor(3);
    const Eigen::VectorXd sigma0 = Eigen::VectorXd::Ones(3);
    SigmaAdaptation::floor_factor(hess, se, 0, factor);
    SigmaAdaptation::noise_floor(0.02, false, factor, sigma0, floor);
    assert_close(floor[0], 0.1);
    assert_close(floor[1], std::sqrt(0.08));
    assert_true(floor[2] == 1.0);
    assert_close(0.5 * 4.0 * floor[0] * floor[0], 0.02); // at the floor 1/2 |H| sigma^2 = s
    SigmaAdaptation::noise_floor(0.02, true, factor, sigma0, floor);
    assert_close(floor[0], 0.1 * std::pow(2.0, -0.25));
    assert_close(floor[1], std::sqrt(0.08) * std::pow(2.0, -0.25));
    assert_true(floor[2] == 1.0);
    assert_close(4.0 * floor[0] * floor[0], std::sqrt(2.0) * 0.02); // |H| sigma^2 = sqrt(2) s
    SigmaAdaptation::noise_floor(0.0, true, factor, sigma0, floor);
    assert_true(floor.isZero(0.0));
}

} // namespace

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_one_step_moves_half_way_to_the_inverse_square_root_shape),
    cmocka_unit_test(test_repeated_steps_converge_to_equal_curvature_signals),
    cmocka_unit_test(test_a_step_changes_sigma_by_at_most_a_factor_two),
    cmocka_unit_test(test_unknown_curvatures_leave_their_sigma_alone),
    cmocka_unit_test(test_the_geometric_mean_never_exceeds_sigma0s),
    cmocka_unit_test(test_shaping_stays_within_its_bounds),
    cmocka_unit_test(test_the_noise_floor_of_samples_and_of_pairs),
)
