// Eigen-decomposition A = V diag(lambda) V^T of a symmetric matrix by
// Householder tridiagonalization and implicit QL (EISPACK's tred2 and tql2,
// the algorithm of Eigen's SelfAdjointEigenSolver), in workspace allocated
// once: Eigen's own solver allocates inside compute(), which the
// ask/tell/step loop must never do.
#pragma once

#include <Eigen/Core>

namespace libnpgpe {

class SymmetricEigen {
public:
    explicit SymmetricEigen(Eigen::Index dim) : v_(dim, dim), lambda_(dim), e_(dim) {}

    // Decomposes the symmetric part of A (dim x dim). Returns false if A is not
    // finite or QL does not converge (60 iterations for one eigenvalue; two or
    // three are usual); the results are then unspecified. The eigenvalues come
    // in no particular order, column i of the eigenvectors belonging to the i-th.
    bool compute(const Eigen::MatrixXd &A) noexcept;

    const Eigen::VectorXd &eigenvalues() const noexcept { return lambda_; }
    const Eigen::MatrixXd &eigenvectors() const noexcept { return v_; }

private:
    void tridiagonalize() noexcept;
    bool diagonalize() noexcept;

    Eigen::MatrixXd v_;       // the matrix, then the eigenvectors
    Eigen::VectorXd lambda_;  // the diagonal, then the eigenvalues
    Eigen::VectorXd e_;       // the off-diagonal
};

} // namespace libnpgpe
