// The eigen-decomposition behind the Newton step and the regression fit,
// against truths it does not compute: the matrix rebuilt from V diag(l) V^T,
// V^T V = I, spectra fixed in advance (a random orthogonal similarity of a
// chosen diagonal, the closed form of the second-difference matrix), Eigen's
// SelfAdjointEigenSolver, and exact power-of-two scaling.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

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

namespace {

const double eps = std::numeric_limits<double>::epsilon();

MatrixXd gaussian(std::mt19937 &rng, int d)
{
    std::normal_distribution<double> n(0.0, 1.0);
    MatrixXd G(d, d);
    for (int i = 0; i < d; ++i)
        for (int j = 0; j < d; ++j)
            G(i, j) = n(rng);
    return G;
}

MatrixXd random_symmetric(std::mt19937 &rng, int d)
{
    const MatrixXd A = gaussian(rng, d);
    return 0.5 * (A + A.transpose());
}

// The Q factor of a Gaussian matrix: a random orthogonal matrix.
MatrixXd random_orthogonal(std::mt19937 &rng, int d)
{
    return Eigen::HouseholderQR<MatrixXd>(gaussian(rng, d)).householderQ();
}

VectorXd sorted(VectorXd v)
{
    std::sort(v.data(), v.data() + v.size());
    return v;
}

// Backward-stable decomposition: |V diag(l) V^T - A| and |V^T V - I| of a few
// d eps (Golub & Van Loan, Sec. 8.3); 10 d eps leaves room for the constant.
void assert_decomposes(const libnpgpe::SymmetricEigen &eig, const MatrixXd &A)
{
    const Eigen::Index d = A.rows();
    const MatrixXd &V = eig.eigenvectors();
    const MatrixXd back = V * eig.eigenvalues().asDiagonal() * V.transpose();
    const double scale = std::max(A.stableNorm(), std::numeric_limits<double>::min());
    assert_true((back - A).stableNorm() <= 10.0 * double(d) * eps * scale);
    assert_true((V.transpose() * V - MatrixXd::Identity(d, d)).norm() <= 10.0 * double(d) * eps);
}

} // namespace

static void test_random_matrices_are_rebuilt_from_orthonormal_eigenvectors(void **)
{
    std::mt19937 rng(1);
    for (int d : {1, 2, 3, 6, 20, 100}) {
        libnpgpe::SymmetricEigen eig(d); // one object, reused as in the engine
        for (int rep = 0; rep < 5; ++rep) {
            const MatrixXd A = random_symmetric(rng, d);
            assert_true(eig.compute(A));
            assert_decomposes(eig, A);
            Eigen::SelfAdjointEigenSolver<MatrixXd> ref(A, Eigen::EigenvaluesOnly);
            assert_true((sorted(eig.eigenvalues()) - ref.eigenvalues()).cwiseAbs().maxCoeff() <=
                        10.0 * d * eps * A.norm());
        }
    }
}

static void test_chosen_spectra_are_recovered(void **)
{
    std::mt19937 rng(2);
    // Distinct, repeated (a cluster the QL shifts must split into orthogonal
    // vectors), graded over 16 orders of magnitude, and singular.
    const std::vector<std::vector<double>> spectra = {
        {-3.0, -1.0, 0.5, 2.0, 4.0, 7.0},
        {1.0, 1.0, 1.0, -2.0, -2.0, 5.0},
        {1e-8, -1e-4, 1.0, -1e4, 1e8, 3.0},
        {0.0, 0.0, 1.0, -1.0, 0.0, 2.0},
    };
    for (const auto &l : spectra) {
        const int d = int(l.size());
        const VectorXd lambda = Eigen::Map<const VectorXd>(l.data(), d);
        const MatrixXd Q = random_orthogonal(rng, d);
        const MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
        libnpgpe::SymmetricEigen eig(d);
        assert_true(eig.compute(A));
        assert_decomposes(eig, A);
        // Weyl: a backward error E moves each eigenvalue by at most |E|_2.
        const double tol = 10.0 * d * eps * lambda.cwiseAbs().maxCoeff();
        assert_true((sorted(eig.eigenvalues()) - sorted(lambda)).cwiseAbs().maxCoeff() <= tol);
    }
}

static void test_second_difference_matrix_has_its_closed_form_spectrum(void **)
{
    // tridiag(-1, 2, -1) of order n: lambda_k = 2 - 2 cos(k pi / (n + 1)),
    // eigenvector sin(j k pi / (n + 1)), j, k = 1..n.
    for (int n : {2, 7, 50, 200}) {
        MatrixXd T = MatrixXd::Zero(n, n);
        for (int i = 0; i < n; ++i) {
            T(i, i) = 2.0;
            if (i + 1 < n)
                T(i, i + 1) = T(i + 1, i) = -1.0;
        }
        libnpgpe::SymmetricEigen eig(n);
        assert_true(eig.compute(T));
        assert_decomposes(eig, T);
        const VectorXd l = eig.eigenvalues();
        std::vector<int> order(std::size_t(n), 0);
        for (int i = 0; i < n; ++i)
            order[std::size_t(i)] = i;
        std::sort(order.begin(), order.end(), [&](int a, int b) { return l[a] < l[b]; });
        for (int k = 1; k <= n; ++k) {
            const double phase = double(k) * M_PI / double(n + 1);
            const int col = order[std::size_t(k - 1)];
            assert_true(std::fabs(l[col] - (2.0 - 2.0 * std::cos(phase))) <= 40.0 * n * eps);
            // The eigenvalues are simple: the vector is the closed form up to sign.
            VectorXd v(n);
            for (int j = 1; j <= n; ++j)
                v[j - 1] = std::sin(double(j) * phase);
            v.normalize();
            const VectorXd w = eig.eigenvectors().col(col);
            const double distance = std::min((v - w).norm(), (v + w).norm());
            // The angle <= |E| / gap (Davis-Kahan); the smallest gap is ~ 3 pi^2 / n^2.
            const double gap = 3.0 * M_PI * M_PI / double((n + 1) * (n + 1));
            assert_true(distance <= 100.0 * n * eps / gap);
        }
    }
}

static void test_power_of_two_scaling_scales_the_eigenvalues_exactly(void **)
{
    // Entries near 1e300 and 1e-300 square out of range: the solver works at
    // unit scale, so 2^k A decomposes to exactly A's vectors and 2^k its values.
    std::mt19937 rng(3);
    const int d = 12;
    const MatrixXd A = random_symmetric(rng, d);
    libnpgpe::SymmetricEigen eig(d), scaled(d);
    assert_true(eig.compute(A));
    for (int k : {-1000, -600, 600, 1000}) {
        const MatrixXd B = A.unaryExpr([k](double x) { return std::ldexp(x, k); });
        assert_true(scaled.compute(B));
        assert_true(scaled.eigenvectors() == eig.eigenvectors());
        for (int i = 0; i < d; ++i)
            assert_true(scaled.eigenvalues()[i] == std::ldexp(eig.eigenvalues()[i], k));
    }
    // And at scales that are not powers of two.
    for (double s : {1e300, 1e-300}) {
        const MatrixXd C = A * s;
        assert_true(scaled.compute(C));
        assert_decomposes(scaled, C);
    }
}

static void test_entries_whose_squares_underflow_beside_unit_ones(void **)
{
    // A block of entries near 1e-170 and one unit entry, last, so that QL
    // meets the block first: its rotations then see values whose squares
    // underflow, where sqrt(x^2 + y^2) would give 0 and a division by it NaN.
    std::mt19937 rng(6);
    for (int d : {4, 12}) {
        MatrixXd A = 1e-170 * random_symmetric(rng, d);
        A(d - 1, d - 1) = 1.0;
        libnpgpe::SymmetricEigen eig(d);
        assert_true(eig.compute(A));
        assert_true(eig.eigenvalues().allFinite() && eig.eigenvectors().allFinite());
        assert_decomposes(eig, A);
    }
}

static void test_only_the_symmetric_part_is_read(void **)
{
    std::mt19937 rng(4);
    const int d = 8;
    const MatrixXd A = gaussian(rng, d);
    const MatrixXd S = 0.5 * (A + A.transpose());
    libnpgpe::SymmetricEigen eig(d);
    assert_true(eig.compute(A));
    assert_decomposes(eig, S);
}

static void test_zero_identity_and_diagonal_matrices(void **)
{
    const int d = 5;
    libnpgpe::SymmetricEigen eig(d);
    assert_true(eig.compute(MatrixXd::Zero(d, d)));
    assert_true(eig.eigenvalues().isZero(0.0));
    assert_decomposes(eig, MatrixXd::Zero(d, d));
    assert_true(eig.compute(MatrixXd::Identity(d, d)));
    assert_true((eig.eigenvalues().array() == 1.0).all());
    assert_decomposes(eig, MatrixXd::Identity(d, d));
    VectorXd diag(d);
    diag << 4.0, -1.0, 0.0, 2.5, -7.0;
    const MatrixXd D = diag.asDiagonal();
    assert_true(eig.compute(D));
    assert_true(sorted(eig.eigenvalues()) == sorted(diag)); // no rotation needed: exact
    assert_decomposes(eig, D);
}

static void test_non_finite_matrices_are_refused(void **)
{
    const int d = 4;
    libnpgpe::SymmetricEigen eig(d);
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        MatrixXd A = MatrixXd::Identity(d, d);
        A(1, 3) = bad;
        assert_false(eig.compute(A));
    }
    // And the object still works afterwards.
    assert_true(eig.compute(MatrixXd::Identity(d, d)));
    assert_decomposes(eig, MatrixXd::Identity(d, d));
}

// Divided over calls under a work budget, the decomposition is bit for bit
// the undivided one; each call overshoots its budget by at most one piece;
// a new begin() abandons one under way; a non-finite matrix fails at once.
static void test_divided_decomposition_is_bit_identical_and_bounded_per_call(void **)
{
    std::mt19937 rng(11);
    for (int d : {1, 2, 3, 7, 40}) {
        const MatrixXd A = random_symmetric(rng, d);
        libnpgpe::SymmetricEigen whole(d);
        assert_true(whole.compute(A));
        for (double budget : {1.0, 50.0, 4.0 * d * d, 1e9}) {
            libnpgpe::SymmetricEigen part(d);
            // Abandon a first decomposition of another matrix half-way.
            libnpgpe::WorkBudget first = libnpgpe::WorkBudget::of(budget);
            part.begin(MatrixXd::Identity(d, d) * 3.0, first);
            (void)part.advance(first);
            libnpgpe::WorkBudget b = libnpgpe::WorkBudget::of(budget);
            part.begin(A, b);
            int calls = 0;
            libnpgpe::Progress p;
            for (;;) {
                p = part.advance(b);
                ++calls;
                assert_true(b.left >= -libnpgpe::SymmetricEigen::largest_piece(d));
                if (p != libnpgpe::Progress::running)
                    break;
                assert_true(calls < 1000000);
                b = libnpgpe::WorkBudget::of(budget);
            }
            assert_true(p == libnpgpe::Progress::done);
            // A budget of one multiply-add does one piece per call: d > 2 needs
            // more calls than there are Householder columns.
            if (budget == 1.0 && d > 2)
                assert_true(calls > d);
            if (budget == 1e9)
                assert_int_equal(calls, 1);
            assert_memory_equal(part.eigenvalues().data(), whole.eigenvalues().data(), sizeof(double) * d);
            assert_memory_equal(part.eigenvectors().data(), whole.eigenvectors().data(), sizeof(double) * d * d);
        }
    }
    libnpgpe::SymmetricEigen e(3);
    MatrixXd bad = MatrixXd::Identity(3, 3);
    bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
    libnpgpe::WorkBudget b = libnpgpe::WorkBudget::of(1.0);
    e.begin(bad, b);
    assert_true(e.advance(b) == libnpgpe::Progress::failed);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_random_matrices_are_rebuilt_from_orthonormal_eigenvectors),
    cmocka_unit_test(test_chosen_spectra_are_recovered),
    cmocka_unit_test(test_second_difference_matrix_has_its_closed_form_spectrum),
    cmocka_unit_test(test_power_of_two_scaling_scales_the_eigenvalues_exactly),
    cmocka_unit_test(test_entries_whose_squares_underflow_beside_unit_ones),
    cmocka_unit_test(test_only_the_symmetric_part_is_read),
    cmocka_unit_test(test_zero_identity_and_diagonal_matrices),
    cmocka_unit_test(test_non_finite_matrices_are_refused),
    cmocka_unit_test(test_divided_decomposition_is_bit_identical_and_bounded_per_call),
)
