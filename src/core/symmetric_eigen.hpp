// Eigen-decomposition A = V diag(lambda) V^T of a symmetric matrix by cyclic
// Jacobi rotations, in workspace allocated once: Eigen's own solver allocates
// inside compute(), which the ask/tell/step loop must never do.
#pragma once

#include <Eigen/Core>

namespace libnpgpe {

class SymmetricEigen {
public:
    explicit SymmetricEigen(Eigen::Index dim) : a_(dim, dim), v_(dim, dim), lambda_(dim) {}

    // Decomposes the symmetric part of A. Returns false if A is not finite.
    bool compute(const Eigen::MatrixXd &A) noexcept;

    const Eigen::VectorXd &eigenvalues() const noexcept { return lambda_; }
    const Eigen::MatrixXd &eigenvectors() const noexcept { return v_; }

private:
    void rotate(Eigen::Index p, Eigen::Index q) noexcept;

    Eigen::MatrixXd a_, v_;
    Eigen::VectorXd lambda_;
};

} // namespace libnpgpe
