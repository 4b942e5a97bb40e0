// The regression estimator of the Newton direction: least squares of the
// returns on the quadratic basis of the standardized perturbation z,
//   R ~ c + b^T z + 1/2 z^T C z,
// so that grad J ~ Sigma^-1/2 b and H J ~ Sigma^-1/2 C Sigma^-1/2. It is the
// best linear control variate of the samples (where the score estimator uses
// one scalar baseline) and exact on a quadratic J from p = (d+1)(d+2)/2
// samples. The normal equations are accumulated in streaming form, O(p^2)
// memory and work per sample, and solved through an eigen-decomposition of
// the Gram matrix that refuses a rank-deficient or ill-conditioned design.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "core/gaussian.hpp"
#include "core/return_scale.hpp"
#include "core/symmetric_eigen.hpp"

namespace libnpgpe {

class RegressionEstimator {
public:
    // Largest dimension accepted: p = 496 coefficients, a 496 x 496 Gram.
    static constexpr std::size_t max_dim = 30;
    // Designs whose Gram matrix has a condition number above this are refused.
    static constexpr double max_condition = 1e12;

    static std::size_t coefficients(std::size_t dim) noexcept { return (dim + 1) * (dim + 2) / 2; }

    explicit RegressionEstimator(Eigen::Index dim); // throws std::bad_alloc; dim 0 allocates nothing

    void reset() noexcept;
    void add(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double ret) noexcept;
    std::size_t count() const noexcept { return n_; }
    bool allocated() const noexcept { return gram_.rows() > 0; }

    enum class Fit { ok, rank_deficient };

    // Writes the gradient and Hessian in theta coordinates, scaled by
    // 2^-exponent() (their ratio, the Newton direction, is not), and the
    // fitted constant c.
    Fit estimate(const Gaussian &dist, Eigen::VectorXd &grad, Eigen::MatrixXd &hess, double &c) noexcept;
    int exponent() const noexcept { return scale_.exponent(); }

private:
    friend class Checkpoint;
    void basis(const Eigen::Ref<const Eigen::VectorXd> &z, double sign) noexcept;

    Eigen::Index dim_;
    Eigen::MatrixXd gram_; // sum phi phi^T, upper triangle
    Eigen::VectorXd rhs_;  // sum phi (R - R_0), scaled
    Eigen::VectorXd phi_, beta_, coeff_;
    SymmetricEigen eig_;
    ReturnScale scale_;
    std::size_t n_ = 0;
};

} // namespace libnpgpe
