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
                bool modified = false;
                assert_true(newton.compute(H, g, 1e-6, delta, modified) == libnpgpe::NewtonDirection::Outcome::ok);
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
    bool modified = false;
    assert_true(newton.compute(MatrixXd::Zero(3, 3), g, 1e-6, delta, modified) ==
                libnpgpe::NewtonDirection::Outcome::zero_hessian);
    MatrixXd bad = MatrixXd::Identity(3, 3);
    bad(1, 2) = bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
    assert_true(newton.compute(bad, g, 1e-6, delta, modified) == libnpgpe::NewtonDirection::Outcome::not_finite);
}

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eigen_decomposition_reconstructs_matrix),
        cmocka_unit_test(test_modified_step_is_ascent_for_any_hessian),
        cmocka_unit_test(test_zero_hessian_is_reported),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
