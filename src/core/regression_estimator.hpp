// The regression estimator of the Newton direction: least squares of the
// returns on the quadratic basis of the standardized perturbation z,
//   R ~ c + b^T z + 1/2 z^T C z,
// so that grad J ~ Sigma^-1/2 b and H J ~ Sigma^-1/2 C Sigma^-1/2. It is the
// best linear control variate of the samples (where the score estimator uses
// one scalar baseline) and exact on a quadratic J from p = (d+1)(d+2)/2
// samples. The normal equations are accumulated in streaming form, O(p^2)
// memory and work per sample, and solved through an eigen-decomposition of
// the Gram matrix that refuses a rank-deficient or ill-conditioned design.
// The residual sum of squares, RSS = sum r^2 - beta^T Phi^T r, gives the
// noise variance s^2 = RSS / (n - p) and the standard errors of the
// coefficients, s^2 (Phi^T Phi)^-1, from the same decomposition. Under
// sample reuse a ring sample that averages m evaluations enters with the
// weight RepeatWeight gives it (weighted least squares: Phi^T W Phi, with
// RSS = sum w r^2 over the n samples), so that s^2 stays the variance of one
// evaluation.
#pragma once

#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "core/gaussian.hpp"
#include "core/min_norm_fit.hpp"
#include "core/noise_estimate.hpp"
#include "core/return_scale.hpp"
#include "core/sample_ring.hpp"
#include "core/symmetric_eigen.hpp"
#include "core/work_budget.hpp"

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
    // Starts again from the ring's samples that lie within `radius` of the
    // mean in the standardized metric |(theta - mu) ./ sigma| (newest first),
    // or within the reach of the set_nearest() samples nearest to it where
    // that is wider, up to max_reach * radius; returns how many were taken.
    std::size_t refit_from(const SampleRing &ring, const Gaussian &dist, double radius) noexcept;
    // The fits from the ring take at least the n samples nearest to the mean
    // (0: those within the radius alone), as far as max_reach radii out.
    void set_nearest(std::size_t n) noexcept { nearest_ = n; }
    static constexpr double max_reach = 2.0;
    // The fit's costly part, divisible over calls: under sample reuse
    // (`reuse`) refit_from()'s O(p^2) per sample, then the eigen-decomposition
    // of the Gram matrix, O(p^3), or, with fewer than p samples and a
    // `prior` (else null), the factorization of interpolate()'s fit. Returns
    // true once done, false when the budget is spent first (call again, with
    // the same arguments, to go on). estimate() and interpolate() then
    // solve; without prepare() they do all at once.
    bool prepare(bool reuse, const SampleRing &ring, const Gaussian &dist, double radius,
                 const Eigen::MatrixXd *prior, WorkBudget &budget) noexcept;
    // After a successful estimate() on refit_from's samples (same ring and
    // distribution): the residual sum of squares from the residuals themselves.
    void residuals_from(const SampleRing &ring, const Gaussian &dist) noexcept;
    std::size_t count() const noexcept { return n_; }
    // How the fits from the ring weigh a sample that averages repeated
    // evaluations (SampleRing::evaluations).
    void set_repeat_weight(RepeatWeight w) noexcept { repeat_ = w; }
    bool allocated() const noexcept { return gram_.rows() > 0; }

    enum class Fit { ok, rank_deficient };

    // Writes the gradient and Hessian in theta coordinates, scaled by
    // 2^-exponent() (their ratio, the Newton direction, is not), and the
    // fitted constant c.
    Fit estimate(const Gaussian &dist, Eigen::VectorXd &grad, Eigen::MatrixXd &hess, double &c) noexcept;
    int exponent() const noexcept { return scale_.exponent(); }

    // After refit_from took fewer than p but at least
    // MinNormFit::min_points(dim) samples: the quadratic through them whose
    // Hessian differs least in Frobenius norm, in the standardized
    // coordinates z, from `prior` (theta coordinates, unscaled; zero for the
    // least-norm model), written as estimate() writes its fit. It has no
    // residual degree of freedom: standard_errors() gives +infinity.
    Fit interpolate(const SampleRing &ring, const Gaussian &dist, const Eigen::MatrixXd &prior,
                    Eigen::VectorXd &grad, Eigen::MatrixXd &hess, double &c) noexcept;

    // After a successful estimate(): the standard errors of its gradient and
    // Hessian entries from the residuals (s^2 (Phi^T Phi)^-1), in theta
    // coordinates and scaled by 2^-exponent() as estimate()'s outputs;
    // +infinity when the fit has no residual degree of freedom (n = p).
    // `noise_sd` (unscaled), when below the residual sd s, replaces s: the
    // noise measured apart from the model misfit that s also holds
    // (+infinity: s).
    void standard_errors(const Gaussian &dist, Eigen::VectorXd &grad_se, Eigen::MatrixXd &hess_se,
                         double noise_sd = std::numeric_limits<double>::infinity()) const noexcept;
    // After a successful estimate(): the residual standard deviation s of
    // the returns, unscaled, and its degrees of freedom n - p (0: unknown, s NaN).
    double noise_sd() const noexcept;
    std::size_t residual_dof() const noexcept;

    // The normal equations (core/checkpoint_io.hpp): only the upper triangle
    // of the Gram matrix is state (estimate() mirrors it before each solve).
    // The estimator is allocated by its owner before a read.
    template <class Io>
    void fields(Io &io)
    {
        io.count("n", n_);
        scale_.fields(io, ReturnScale::reference_first);
        io.f64_upper("gram", gram_, "gram");
        io.f64s("rhs", rhs_, "p");
    }
    // The sum of squared returns, stored apart since format version 2.
    template <class Io>
    void residual_fields(Io &io)
    {
        io.f64("rr", rr_);
    }
    // After a load: nullptr if the sums are those of n_min <= n <= n_max
    // samples, else what is wrong.
    const char *check(std::size_t n_min, std::size_t n_max) const noexcept;

private:
    void basis(const Eigen::Ref<const Eigen::VectorXd> &z, double sign) noexcept;
    void to_theta(const Gaussian &dist, double c_scaled, Eigen::VectorXd &grad, Eigen::MatrixXd &hess,
                  double &c) const noexcept; // from beta_
    // z_ = the k-th ring sample standardized; whether the refit takes it.
    bool near(const SampleRing &ring, std::size_t k, const Gaussian &dist) noexcept;
    // The extent of a refit from the ring: the radius, or the set_nearest()
    // samples' reach within max_reach radii; its work into the budget.
    void begin_refit(const SampleRing &ring, const Gaussian &dist, double radius, WorkBudget &budget) noexcept;
    // A sample of weight w >= 1 (RepeatWeight) into the sums.
    void add_sample(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double ret, double w = 1.0) noexcept;
    bool refit(const SampleRing &ring, const Gaussian &dist, WorkBudget &budget) noexcept;
    void begin_decomposition(WorkBudget &budget) noexcept;
    bool begin_interpolation(const SampleRing &ring, const Gaussian &dist, const Eigen::MatrixXd &prior) noexcept;
    bool finish_stage(WorkBudget &budget) noexcept;

    // Where a divided prepare() stands: refitting from ring sample cursor_,
    // decomposing or interpolating, or ready for estimate() (decomposed_:
    // the decomposition succeeded; false with fewer than p samples) and
    // interpolate() (interpolated_: its solve succeeded, tried_: it ran).
    enum class Stage { idle, refit, decompose, interpolate, ready };
    Stage stage_ = Stage::idle;
    std::size_t cursor_ = 0;
    bool decomposed_ = false, interpolated_ = false, tried_ = false;

    Eigen::Index dim_;
    Eigen::MatrixXd gram_; // sum phi phi^T, upper triangle
    Eigen::VectorXd rhs_;  // sum phi (R - R_0), scaled
    Eigen::VectorXd phi_, beta_, coeff_, z_;
    SymmetricEigen eig_;
    MinNormFit interp_; // fits from fewer than p samples
    Eigen::MatrixXd prior_z_, curv_z_; // their prior and fitted curvature in z
    ReturnScale scale_;
    RepeatWeight repeat_;
    std::size_t n_ = 0, nearest_ = 0;
    double extent_ = 0.0; // the standardized radius of the last refit
    double rr_ = 0.0;  // sum (R - R_0)^2, scaled by 2^-2 exponent
    double rss_ = 0.0; // residual sum of squares of the last fit, scaled likewise
};

} // namespace libnpgpe
