// The quadratic through fewer points than it has coefficients, of least
// Frobenius norm change: the model
//   q(z) = c + b^T z + 1/2 z^T C z,   q(z_k) = r_k for every point,
// whose curvature C = C0 + alpha I + D minimizes ||D||_F for a given prior
// C0, the mean curvature alpha left free: NEWUOA's and BOBYQA's least
// Frobenius norm update (Powell 2004, 2009) with the multiples of the
// identity, in the standardized coordinates z of the search distribution,
// added to the unpenalized part. So a model that is isotropic in z, as a
// sphere is for equal sigmas, is recovered from d + 2 points, and the first
// model (C0 = 0) is the isotropic curvature plus the least traceless change.
// D = 1/2 sum_k mu_k z_k z_k^T with sum_k mu_k L_k = 0, L_k = [1, z_k, |z_k|^2/2]:
// the KKT system
//   [A  L] [mu]   [r - 1/2 z^T C0 z]
//   [L' 0] [g ] = [0               ],  A_kl = (z_k.z_l)^2 / 4,  g = [c, b, alpha],
// solved through B = A + L L^T, which is positive definite exactly when the
// points can be interpolated by some quadratic (the rows of the quadratic
// basis are independent), by two Cholesky factorizations (n x n and
// (d+2) x (d+2)) in workspace allocated once. The solve can be divided over
// calls (begin, advance under a WorkBudget, result), bit for bit the
// undivided one: its pieces are one point of the factorization and one
// column of the solves.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "core/work_budget.hpp"

namespace libnpgpe {

class MinNormFit {
public:
    // dim parameters, room for max_points points. Throws std::bad_alloc; dim 0 allocates nothing.
    MinNormFit(Eigen::Index dim, Eigen::Index max_points);

    // The fewest points a fit accepts: dim + 2, as many as the unpenalized
    // part [c, b, alpha] has coefficients.
    static std::size_t min_points(std::size_t dim) noexcept { return dim + 2; }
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
    // min_points() remain or their unpenalized part is ill-conditioned (outputs
    // then unspecified).
    bool solve(const Eigen::MatrixXd &C0, double &c, Eigen::VectorXd &b, Eigen::MatrixXd &C) noexcept;

    // solve() divided: begin() with the prior (which must outlive the
    // solve), advance() until it returns done or failed, then result().
    // Points may not be added in between.
    void begin(const Eigen::MatrixXd &C0) noexcept;
    Progress advance(WorkBudget &budget) noexcept;
    bool result(double &c, Eigen::VectorXd &b, Eigen::MatrixXd &C) const noexcept;

private:
    enum class Stage { factor, solve, finish, done, failed };
    void factor_point(Eigen::Index j) noexcept;
    void begin_solves() noexcept;
    bool finish() noexcept;
    double ell(Eigen::Index k, Eigen::Index i) const noexcept; // L_ki

    Eigen::Index dim_;
    Eigen::MatrixXd z_;     // the points, one per column
    Eigen::VectorXd r_;     // their values, then the right-hand side
    Eigen::MatrixXd B_;     // B, then its Cholesky factor
    Eigen::MatrixXd X_;     // L, then B^-1 L
    Eigen::MatrixXd S_;     // L^T B^-1 L, then its factor
    Eigen::VectorXd g_, y_; // [c, b, alpha]; B^-1 (r - 1/2 z^T C0 z), then mu
    Eigen::VectorXd t_;     // C0 z
    std::size_t n_ = 0;
    // Where a divided solve stands: the next point to factorize and the
    // points kept so far, then the next column of the solves.
    Stage stage_ = Stage::failed;
    const Eigen::MatrixXd *c0_ = nullptr;
    Eigen::Index next_ = 0, kept_ = 0, col_ = 0;
};

} // namespace libnpgpe
