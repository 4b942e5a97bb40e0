// The modified Newton direction: an ascent direction for every indefinite or
// positive Hessian estimate, the plain Newton step where the estimate is
// negative definite (checked against Eigen's LDLT solve), and the
// eigen-decomposition it rests on (checked by reconstruction).
#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <random>

#include "core/newton_direction.hpp"
#include "core/symmetric_eigen.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using Eigen::MatrixXd;
using Eigen::VectorXd;

static MatrixXd random_symmetric(std::mt19937 &rng, int d, double shift)
{
    std::normal_distribution<double> n(0.0, 1.0);
    MatrixXd A(d, d);
    for (int i = 0; i < d; ++i)
        for (int j = 0; j < d; ++j)
            A(i, j) = n(rng);
    return 0.5 * (A + A.transpose()) + shift * MatrixXd::Identity(d, d);
}

static void test_eigen_decomposition_reconstructs_matrix(void **)
{
    std::mt19937 rng(1);
    for (int d : {1, 2, 3, 6, 20, 50}) {
        for (int rep = 0; rep < 5; ++rep) {
            const MatrixXd A = random_symmetric(rng, d, 0.0);
            libnpgpe::SymmetricEigen eig(d);
            assert_true(eig.compute(A));
            const MatrixXd &V = eig.eigenvectors();
            const MatrixXd back = V * eig.eigenvalues().asDiagonal() * V.transpose();
            assert_true((back - A).norm() <= 1e-12 * (1.0 + A.norm()));
            assert_true((V.transpose() * V - MatrixXd::Identity(d, d)).norm() <= 1e-12 * d);
            // Same spectrum as Eigen's own solver.
            Eigen::SelfAdjointEigenSolver<MatrixXd> ref(A);
            VectorXd mine = eig.eigenvalues();
            std::sort(mine.data(), mine.data() + d);
            assert_true((mine - ref.eigenvalues()).norm() <= 1e-11 * (1.0 + A.norm()));
        }
    }
}

// The paper's floor alone: delta_rel = 1e-6, no noise term.
static libnpgpe::NewtonDirection::Floor paper_floor()
{
    libnpgpe::NewtonDirection::Floor f;
    f.delta_rel = 1e-6;
    return f;
}

static void test_modified_step_is_ascent_for_any_hessian(void **)
{
    std::mt19937 rng(2);
    std::normal_distribution<double> n(0.0, 1.0);
    int modified_count = 0, tried = 0;
    for (int d : {1, 2, 3, 6, 12}) {
        libnpgpe::NewtonDirection newton(d);
        for (double shift : {-3.0, 0.0, 3.0, 10.0}) { // mostly negative ... indefinite ... positive
            for (int rep = 0; rep < 50; ++rep) {
                const MatrixXd H = random_symmetric(rng, d, shift);
                VectorXd g(d), delta(d);
                for (int i = 0; i < d; ++i)
                    g[i] = n(rng);
                bool modified = false, noisy = false;
                assert_true(newton.compute(H, g, paper_floor(), delta, modified, noisy) ==
                            libnpgpe::NewtonDirection::Outcome::ok);
                assert_false(noisy);
                ++tried;
                assert_true(g.dot(delta) > 0.0);
                Eigen::SelfAdjointEigenSolver<MatrixXd> ref(H);
                const bool negative_definite = ref.eigenvalues().maxCoeff() < -1e-6 * ref.eigenvalues().cwiseAbs().maxCoeff();
                assert_true(modified == !negative_definite);
                modified_count += modified;
                if (negative_definite) { // the plain Newton step -H^-1 g
                    const VectorXd plain = -H.ldlt().solve(g);
                    assert_true((delta - plain).norm() <= 1e-9 * (1.0 + plain.norm()));
                }
            }
        }
    }
    print_message("%d of %d Hessians needed modification\n", modified_count, tried);
    assert_true(modified_count > tried / 3);
}

static void test_zero_hessian_is_reported(void **)
{
    libnpgpe::NewtonDirection newton(3);
    VectorXd g = VectorXd::Ones(3), delta(3);
    bool modified = false, noisy = false;
    assert_true(newton.compute(MatrixXd::Zero(3, 3), g, paper_floor(), delta, modified, noisy) ==
                libnpgpe::NewtonDirection::Outcome::zero_hessian);
    MatrixXd bad = MatrixXd::Identity(3, 3);
    bad(1, 2) = bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
    assert_true(newton.compute(bad, g, paper_floor(), delta, modified, noisy) ==
                libnpgpe::NewtonDirection::Outcome::not_finite);
}

// A diagonal H has V = I, so the standard error of lambda_i is that of H_ii:
// the curvature used is max(|lambda_i|, k se_ii), by hand.
static void test_noise_floor_raises_curvatures_within_their_noise(void **)
{
    libnpgpe::NewtonDirection newton(3);
    MatrixXd H = MatrixXd::Zero(3, 3);
    H(0, 0) = -4.0; // clears 2 se = 0.2
    H(1, 1) = -0.05; // right sign, within its noise
    H(2, 2) = 0.08;  // wrong sign, within its noise
    const MatrixXd se = MatrixXd::Constant(3, 3, 0.1);
    VectorXd g(3), delta(3);
    g << 1.0, 1.0, -1.0;
    libnpgpe::NewtonDirection::Floor floor = paper_floor();
    floor.stderr = &se;
    floor.multiple = 2.0;
    bool modified = false, noisy = false;
    assert_true(newton.compute(H, g, floor, delta, modified, noisy) == libnpgpe::NewtonDirection::Outcome::ok);
    assert_true(modified && noisy);
    assert_true(std::fabs(delta[0] - 1.0 / 4.0) < 1e-12);
    assert_true(std::fabs(delta[1] - 1.0 / 0.2) < 1e-12);
    assert_true(std::fabs(delta[2] + 1.0 / 0.2) < 1e-12);

    // Without the noise floor the same H gives steps of 1/0.05 and 1/0.08.
    assert_true(newton.compute(H, g, paper_floor(), delta, modified, noisy) == libnpgpe::NewtonDirection::Outcome::ok);
    assert_false(noisy);
    assert_true(std::fabs(delta[1] - 1.0 / 0.05) < 1e-9);
}

// The first-order standard error of an eigenvalue against Monte Carlo:
// perturb the distinct entries of a fixed H independently with known
// standard errors and compare the spread of the eigenvalues with the floor
// the direction applies (k = 1, so the floor is s_i itself). 4000
// perturbations: the sample sd has relative error ~ 1/sqrt(2 * 4000) = 1.1 %,
// the first-order formula's own error at perturbations of 1e-3 |lambda| is
// far smaller; 5 % covers both.
static void test_eigenvalue_stderr_matches_monte_carlo(void **)
{
    const int d = 4, reps = 4000;
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0.0, 1.0);
    MatrixXd H = random_symmetric(rng, d, -6.0);
    MatrixXd se(d, d);
    for (int i = 0; i < d; ++i)
        for (int j = i; j < d; ++j)
            se(i, j) = se(j, i) = 1e-3 * (1.0 + 0.5 * i + 0.25 * j);
    Eigen::SelfAdjointEigenSolver<MatrixXd> ref(H);
    VectorXd sum = VectorXd::Zero(d), sum2 = VectorXd::Zero(d);
    for (int r = 0; r < reps; ++r) {
        MatrixXd P = H;
        for (int i = 0; i < d; ++i)
            for (int j = i; j < d; ++j)
                P(i, j) = P(j, i) = H(i, j) + se(i, j) * n(rng);
        Eigen::SelfAdjointEigenSolver<MatrixXd> e(P);
        const VectorXd dl = e.eigenvalues() - ref.eigenvalues();
        sum += dl;
        sum2 += dl.cwiseAbs2();
    }
    // The direction's curvature for eigenvalue i is max(|lambda_i|, s_i): with
    // g = v_i and H shifted so that lambda_i = 0, delta = v_i / s_i.
    libnpgpe::NewtonDirection newton(d);
    for (int i = 0; i < d; ++i) {
        const double mc = std::sqrt(sum2[i] / reps - (sum[i] / reps) * (sum[i] / reps));
        const MatrixXd shifted = H - ref.eigenvalues()[i] * MatrixXd::Identity(d, d);
        const VectorXd g = ref.eigenvectors().col(i);
        VectorXd delta(d);
        libnpgpe::NewtonDirection::Floor floor;
        floor.delta_rel = 1e-300;
        floor.stderr = &se;
        floor.multiple = 1.0;
        bool modified = false, noisy = false;
        assert_true(newton.compute(shifted, g, floor, delta, modified, noisy) == libnpgpe::NewtonDirection::Outcome::ok);
        const double s = 1.0 / delta.norm();
        print_message("eigenvalue %d: propagated se %.4g, Monte Carlo %.4g\n", i, s, mc);
        assert_true(std::fabs(s - mc) <= 0.05 * mc);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_eigen_decomposition_reconstructs_matrix),
    cmocka_unit_test(test_modified_step_is_ascent_for_any_hessian),
    cmocka_unit_test(test_zero_hessian_is_reported),
    cmocka_unit_test(test_noise_floor_raises_curvatures_within_their_noise),
    cmocka_unit_test(test_eigenvalue_stderr_matches_monte_carlo),
)
