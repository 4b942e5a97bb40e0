// The quadratic through fewer points than it has coefficients, of least
// Frobenius norm change: the model
//   q(z) = c + b^T z + 1/2 z^T C z,   q(z_k) = r_k for every point,
// whose curvature C minimizes ||C - C0||_F for a given C0 (NEWUOA's update,
// Powell 2004, and BOBYQA's, Powell 2009; C0 = 0 gives the least Frobenius
// norm model of their first iteration). C - C0 = 1/2 sum_k mu_k z_k z_k^T
// with sum mu_k = 0, sum mu_k z_k = 0: the KKT system
//   [A  L] [mu]   [r - 1/2 z^T C0 z]
//   [L' 0] [g ] = [0               ],  A_kl = (z_k.z_l)^2 / 4,  L_k = [1, z_k],
// solved through B = A + L L^T = [1 + z_k.z_l + (z_k.z_l)^2 / 4], which is
// positive definite exactly when the points can be interpolated by some
// quadratic (the rows of the quadratic basis are independent), so two
// Cholesky factorizations (n x n and (d+1) x (d+1)) do it in workspace
// allocated once.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace libnpgpe {

class MinNormFit {
public:
    // dim parameters, room for max_points points. Throws std::bad_alloc; dim 0 allocates nothing.
    MinNormFit(Eigen::Index dim, Eigen::Index max_points);

    // The fewest points a fit accepts: 2 dim + 1, BOBYQA's initial set, so
    // that the first model has a curvature along as many directions as the
    // points, antithetic pairs included, can give one.
    static std::size_t min_points(std::size_t dim) noexcept { return 2 * dim + 1; }
    // Designs whose factorizations show a condition number above this are refused.
    static constexpr double max_condition = 1e12;

    Eigen::Index capacity() const noexcept { return z_.cols(); }
    std::size_t count() const noexcept { return n_; }
    void clear() noexcept { n_ = 0; }
    // A point z (standardized) with its value r; ignored beyond capacity().
    void add(const Eigen::Ref<const Eigen::VectorXd> &z, double r) noexcept;

    // The model through the points with ||C - C0||_F least (C0, C symmetric,
    // dim x dim; C may alias nothing else). Points that no quadratic through
    // the earlier ones can interpolate independently (a pivot below
    // max_condition^-1 of its diagonal) are dropped, the earliest added kept
    // first; count() then tells how many remain. False if fewer than
    // min_points() remain or their linear part is ill-conditioned (outputs
    // then unspecified).
    bool solve(const Eigen::MatrixXd &C0, double &c, Eigen::VectorXd &b, Eigen::MatrixXd &C) noexcept;

private:
    Eigen::Index dim_;
    Eigen::MatrixXd z_;     // the points, one per column
    Eigen::VectorXd r_;     // their values, then the right-hand side
    Eigen::MatrixXd B_;     // B, then its Cholesky factor
    Eigen::MatrixXd X_;     // L, then B^-1 L
    Eigen::MatrixXd S_;     // L^T B^-1 L, then its factor
    Eigen::VectorXd g_, y_; // [c, b]; B^-1 (r - 1/2 z^T C0 z), then mu
    Eigen::VectorXd t_;     // C0 z
    std::size_t n_ = 0;
};

} // namespace libnpgpe
