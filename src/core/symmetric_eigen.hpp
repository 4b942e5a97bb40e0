// Eigen-decomposition A = V diag(lambda) V^T of a symmetric matrix by
// Householder tridiagonalization and implicit QL (EISPACK's tred2 and tql2,
// the algorithm of Eigen's SelfAdjointEigenSolver), in workspace allocated
// once: Eigen's own solver allocates inside compute(), which the
// ask/tell/step loop must never do. The work can be divided over calls
// (begin, then advance under a WorkBudget until done): the pieces are one
// Householder column, one column of the accumulation and one QL iteration,
// and the result is bit for bit that of compute().
#pragma once

#include <Eigen/Core>

#include "core/work_budget.hpp"

namespace libnpgpe {

class SymmetricEigen {
public:
    explicit SymmetricEigen(Eigen::Index dim) : v_(dim, dim), lambda_(dim), e_(dim) {}

    // Decomposes the symmetric part of A (dim x dim). Returns false if A is not
    // finite or QL does not converge (60 iterations for one eigenvalue; two or
    // three are usual); the results are then unspecified. The eigenvalues come
    // in no particular order, column i of the eigenvectors belonging to the i-th.
    bool compute(const Eigen::MatrixXd &A) noexcept;

    // compute() divided: begin() copies A (n^2 of the budget), advance()
    // goes on until the decomposition is done or failed, or returns
    // `running` once the budget is spent, to be called again. A new begin()
    // abandons a decomposition under way.
    void begin(const Eigen::MatrixXd &A, WorkBudget &budget) noexcept;
    Progress advance(WorkBudget &budget) noexcept;
    // The most work one piece of an n x n decomposition spends: a QL
    // iteration over the whole matrix.
    static double largest_piece(Eigen::Index n) noexcept { return 4.0 * double(n) * double(n); }

    const Eigen::VectorXd &eigenvalues() const noexcept { return lambda_; }
    const Eigen::MatrixXd &eigenvectors() const noexcept { return v_; }

private:
    enum class Stage { reduce, accumulate, ql, done, failed };
    void reduce(Eigen::Index i) noexcept;     // Householder column i (n - 1 down to 1)
    void accumulate(Eigen::Index i) noexcept; // the transformations, column i (0 to n - 2)
    void begin_ql() noexcept;
    bool ql_piece(WorkBudget &budget) noexcept; // false: no convergence
    void finish() noexcept;

    Eigen::MatrixXd v_;       // the matrix, then the eigenvectors
    Eigen::VectorXd lambda_;  // the diagonal, then the eigenvalues
    Eigen::VectorXd e_;       // the off-diagonal
    // Where a divided decomposition stands.
    Stage stage_ = Stage::done;
    Eigen::Index i_ = 0, l_ = 0, m_ = 0; // the column; QL's eigenvalue and the end of its block
    int iter_ = 0;                       // QL iterations for eigenvalue l_, 0: not started
    int shift_ = 0;                      // the matrix was scaled by 2^-shift_
    double f_ = 0.0, tst1_ = 0.0;        // QL's accumulated shift and its norm for the test
};

} // namespace libnpgpe
