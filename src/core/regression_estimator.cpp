#include "core/regression_estimator.hpp"

#include <cmath>
#include <limits>

namespace libnpgpe {

namespace {
Eigen::Index size_for(Eigen::Index dim) { return dim ? Eigen::Index(RegressionEstimator::coefficients(dim)) : 0; }
} // namespace

RegressionEstimator::RegressionEstimator(Eigen::Index dim)
    : dim_(dim), gram_(size_for(dim), size_for(dim)), rhs_(size_for(dim)), phi_(size_for(dim)),
      beta_(size_for(dim)), coeff_(size_for(dim)), z_(dim), eig_(size_for(dim)),
      interp_(dim, size_for(dim) - 1), prior_z_(dim, dim), curv_z_(dim, dim)
{
    reset();
}

void RegressionEstimator::reset() noexcept
{
    stage_ = Stage::idle;
    gram_.setZero();
    rhs_.setZero();
    scale_.reset();
    n_ = 0;
    rr_ = rss_ = 0.0;
}

// phi = [1, z_1 .. z_d, z_i^2 / 2 (i = j), z_i z_j (i < j)] for the sample mu + sign * sigma z.
void RegressionEstimator::basis(const Eigen::Ref<const Eigen::VectorXd> &z, double sign) noexcept
{
    Eigen::Index k = 0;
    phi_[k++] = 1.0;
    for (Eigen::Index i = 0; i < dim_; ++i)
        phi_[k++] = sign * z[i];
    for (Eigen::Index i = 0; i < dim_; ++i)
        for (Eigen::Index j = i; j < dim_; ++j)
            phi_[k++] = (i == j ? 0.5 : 1.0) * z[i] * z[j];
}

void RegressionEstimator::add(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double ret) noexcept
{
    stage_ = Stage::idle; // the sums change: a preparation under way is stale
    add_sample(z, sign, ret);
}

void RegressionEstimator::add_sample(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double ret,
                                     double w) noexcept
{
    basis(z, sign);
    const double weight = w * std::fmax(1.0, phi_.cwiseAbs().maxCoeff());
    if (const int k = scale_.admit(ret, weight, n_)) {
        rhs_ *= std::ldexp(1.0, -k);
        rr_ = std::ldexp(rr_, -2 * k);
    }
    const double r = scale_.scaled(ret);
    rr_ += w * r * r;
    const Eigen::Index p = phi_.size();
    for (Eigen::Index j = 0; j < p; ++j) // upper triangle, column by column
        gram_.col(j).head(j + 1).noalias() += (w * phi_[j]) * phi_.head(j + 1);
    rhs_.noalias() += (w * r) * phi_;
    ++n_;
}

bool RegressionEstimator::near(const SampleRing &ring, std::size_t k, const Gaussian &dist) noexcept
{
    z_ = (ring.theta(k) - dist.mu).cwiseQuotient(dist.sigma);
    return z_.squaredNorm() <= extent_ * extent_;
}

void RegressionEstimator::begin_refit(const SampleRing &ring, const Gaussian &dist, double radius,
                                      WorkBudget &budget) noexcept
{
    extent_ = radius;
    if (nearest_ == 0)
        return;
    // Slack for the rounding of a squared distance's root, so that the
    // farthest of the nearest samples is taken.
    const double reach = ring.reach(dist.mu, dist.sigma, nearest_) * (1.0 + 0x1p-40);
    extent_ = std::fmax(radius, std::fmin(reach, max_reach * radius));
    budget.spend(double(ring.size()) * double(dim_ + 1));
}

std::size_t RegressionEstimator::refit_from(const SampleRing &ring, const Gaussian &dist, double radius) noexcept
{
    WorkBudget all = WorkBudget::unlimited();
    reset();
    cursor_ = 0;
    begin_refit(ring, dist, radius, all);
    refit(ring, dist, all);
    return n_;
}

// The sums from ring sample cursor_ on: true once every sample is in,
// false when the budget is spent first.
bool RegressionEstimator::refit(const SampleRing &ring, const Gaussian &dist, WorkBudget &budget) noexcept
{
    const double per_sample = double(phi_.size()) * double(phi_.size() + 3) / 2.0;
    for (; cursor_ < ring.size(); ++cursor_) {
        if (budget.spent())
            return false;
        if (near(ring, cursor_, dist)) {
            add_sample(z_, 1.0, ring.ret(cursor_), repeat_.of(ring.evaluations(cursor_)));
            budget.spend(per_sample);
        } else {
            budget.spend(double(dim_));
        }
    }
    return true;
}

bool RegressionEstimator::prepare(bool reuse, const SampleRing &ring, const Gaussian &dist, double radius,
                                  const Eigen::MatrixXd *prior, WorkBudget &budget) noexcept
{
    if (stage_ == Stage::idle) {
        if (reuse) {
            reset();
            stage_ = Stage::refit;
            cursor_ = 0;
            begin_refit(ring, dist, radius, budget);
        } else {
            begin_decomposition(budget);
        }
    }
    if (stage_ == Stage::refit) {
        if (!refit(ring, dist, budget))
            return false;
        // Fewer samples than coefficients: the interpolant, if a prior allows it.
        if (n_ < static_cast<std::size_t>(gram_.rows()) && prior) {
            stage_ = Stage::ready;
            decomposed_ = interpolated_ = false;
            tried_ = true;
            if (begin_interpolation(ring, dist, *prior))
                stage_ = Stage::interpolate;
        } else {
            begin_decomposition(budget);
        }
    }
    return finish_stage(budget);
}

// The decomposition or the interpolant of prepare(): true once ready.
bool RegressionEstimator::finish_stage(WorkBudget &budget) noexcept
{
    if (stage_ != Stage::decompose && stage_ != Stage::interpolate)
        return stage_ == Stage::ready;
    const bool decomposing = stage_ == Stage::decompose;
    const Progress p = decomposing ? eig_.advance(budget) : interp_.advance(budget);
    if (p == Progress::running)
        return false;
    (decomposing ? decomposed_ : interpolated_) = p == Progress::done;
    stage_ = Stage::ready;
    return true;
}

// Starts decomposing the Gram matrix of the sums (ready at once, with
// nothing to decompose, below p samples).
void RegressionEstimator::begin_decomposition(WorkBudget &budget) noexcept
{
    const Eigen::Index p = gram_.rows();
    decomposed_ = tried_ = false;
    stage_ = Stage::ready;
    if (n_ < static_cast<std::size_t>(p))
        return;
    // SymmetricEigen reads the symmetric part: mirror the upper triangle.
    for (Eigen::Index j = 0; j < p; ++j)
        for (Eigen::Index i = j + 1; i < p; ++i)
            gram_(i, j) = gram_(j, i);
    eig_.begin(gram_, budget);
    stage_ = Stage::decompose;
}

void RegressionEstimator::residuals_from(const SampleRing &ring, const Gaussian &dist) noexcept
{
    rss_ = 0.0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
        if (!near(ring, k, dist))
            continue;
        basis(z_, 1.0);
        const double r = scale_.scaled(ring.ret(k)) - phi_.dot(beta_);
        rss_ += repeat_.of(ring.evaluations(k)) * r * r;
    }
}

RegressionEstimator::Fit RegressionEstimator::estimate(const Gaussian &dist, Eigen::VectorXd &grad,
                                                       Eigen::MatrixXd &hess, double &c) noexcept
{
    // Without prepare(), or after a refit left unfinished: the sums as they are, at once.
    WorkBudget all = WorkBudget::unlimited();
    if (stage_ != Stage::ready && stage_ != Stage::decompose)
        begin_decomposition(all);
    finish_stage(all);
    if (!decomposed_)
        return Fit::rank_deficient;
    const Eigen::VectorXd &lambda = eig_.eigenvalues();
    const double largest = lambda.maxCoeff();
    if (!(largest > 0.0) || !(lambda.minCoeff() * max_condition > largest))
        return Fit::rank_deficient;
    coeff_.noalias() = eig_.eigenvectors().transpose() * rhs_;
    coeff_.array() /= lambda.array();
    beta_.noalias() = eig_.eigenvectors() * coeff_;
    rss_ = std::fmax(0.0, rr_ - beta_.dot(rhs_));

    to_theta(dist, beta_[0], grad, hess, c);
    return Fit::ok;
}

// Back to theta from the coefficients in beta_ (the constant given apart):
// grad_i = b_i / sigma_i, H_ij = C_ij / (sigma_i sigma_j).
void RegressionEstimator::to_theta(const Gaussian &dist, double c_scaled, Eigen::VectorXd &grad,
                                   Eigen::MatrixXd &hess, double &c) const noexcept
{
    const Eigen::VectorXd &sigma = dist.sigma;
    c = std::ldexp(c_scaled, scale_.exponent()) + scale_.reference();
    Eigen::Index k = 1 + dim_;
    for (Eigen::Index i = 0; i < dim_; ++i) {
        grad[i] = beta_[1 + i] / sigma[i];
        for (Eigen::Index j = i; j < dim_; ++j, ++k)
            hess(i, j) = hess(j, i) = beta_[k] / (sigma[i] * sigma[j]);
    }
}

// The points of interpolate()'s fit and its prior in z and in the returns'
// scale, C0_ij = sigma_i sigma_j H_ij 2^-exponent; false if the fit does not
// apply (at least p, or fewer than MinNormFit::min_points, samples).
bool RegressionEstimator::begin_interpolation(const SampleRing &ring, const Gaussian &dist,
                                              const Eigen::MatrixXd &prior) noexcept
{
    if (!allocated() || n_ >= static_cast<std::size_t>(gram_.rows()) ||
        n_ < MinNormFit::min_points(static_cast<std::size_t>(dim_)))
        return false;
    interp_.clear();
    for (std::size_t k = 0; k < ring.size(); ++k)
        if (near(ring, k, dist))
            interp_.add(z_, scale_.scaled(ring.ret(k)));
    const Eigen::VectorXd &sigma = dist.sigma;
    for (Eigen::Index j = 0; j < dim_; ++j)
        for (Eigen::Index i = 0; i < dim_; ++i)
            prior_z_(i, j) = std::ldexp(sigma[i] * sigma[j] * prior(i, j), -scale_.exponent());
    if (!prior_z_.allFinite())
        return false;
    interp_.begin(prior_z_);
    return true;
}

RegressionEstimator::Fit RegressionEstimator::interpolate(const SampleRing &ring, const Gaussian &dist,
                                                          const Eigen::MatrixXd &prior, Eigen::VectorXd &grad,
                                                          Eigen::MatrixXd &hess, double &c) noexcept
{
    if (stage_ != Stage::ready || !tried_) { // not prepared: at once
        WorkBudget all = WorkBudget::unlimited();
        tried_ = true;
        interpolated_ = begin_interpolation(ring, dist, prior) && interp_.advance(all) == Progress::done;
        stage_ = Stage::ready;
    }
    double c_scaled = 0.0;
    if (!interpolated_ || !interp_.result(c_scaled, z_, curv_z_))
        return Fit::rank_deficient;
    // Into beta_'s layout, so that the fit reads back as estimate()'s.
    beta_[0] = c_scaled;
    beta_.segment(1, dim_) = z_;
    Eigen::Index k = 1 + dim_;
    for (Eigen::Index i = 0; i < dim_; ++i)
        for (Eigen::Index j = i; j < dim_; ++j, ++k)
            beta_[k] = 0.5 * (curv_z_(i, j) + curv_z_(j, i));
    rss_ = 0.0;
    to_theta(dist, c_scaled, grad, hess, c);
    return Fit::ok;
}

std::size_t RegressionEstimator::residual_dof() const noexcept
{
    const std::size_t p = static_cast<std::size_t>(gram_.rows());
    return n_ > p ? n_ - p : 0;
}

double RegressionEstimator::noise_sd() const noexcept
{
    const std::size_t dof = residual_dof();
    if (dof == 0)
        return std::nan("");
    return std::ldexp(std::sqrt(rss_ / static_cast<double>(dof)), scale_.exponent());
}

void RegressionEstimator::standard_errors(const Gaussian &dist, Eigen::VectorXd &grad_se,
                                          Eigen::MatrixXd &hess_se, double noise_sd) const noexcept
{
    const std::size_t dof = residual_dof();
    if (dof == 0) {
        grad_se.setConstant(std::numeric_limits<double>::infinity());
        hess_se.setConstant(std::numeric_limits<double>::infinity());
        return;
    }
    const double noise = std::ldexp(noise_sd, -scale_.exponent()); // in the scaled returns
    const double s2 = std::fmin(rss_ / static_cast<double>(dof), noise * noise);
    const Eigen::MatrixXd &v = eig_.eigenvectors();
    const Eigen::VectorXd &lambda = eig_.eigenvalues();
    // Var beta_k = s^2 [(Phi^T Phi)^-1]_kk = s^2 sum_l V_kl^2 / lambda_l.
    auto se = [&](Eigen::Index k) {
        return std::sqrt(s2 * (v.row(k).array().square() / lambda.transpose().array()).sum());
    };
    const Eigen::VectorXd &sigma = dist.sigma;
    Eigen::Index k = 1 + dim_;
    for (Eigen::Index i = 0; i < dim_; ++i) {
        grad_se[i] = se(1 + i) / sigma[i];
        for (Eigen::Index j = i; j < dim_; ++j, ++k)
            hess_se(i, j) = hess_se(j, i) = se(k) / (sigma[i] * sigma[j]);
    }
}

const char *RegressionEstimator::check(std::size_t n_min, std::size_t n_max) const noexcept
{
    if (!std::isfinite(rr_) || rr_ < 0.0)
        return "noise estimate out of range";
    bool ok = n_ >= n_min && n_ <= n_max && scale_.valid(n_) && rhs_.allFinite() && (n_ > 0 || rhs_.isZero(0.0));
    for (Eigen::Index j = 0; ok && j < gram_.cols(); ++j)
        for (Eigen::Index i = 0; ok && i <= j; ++i)
            ok = std::isfinite(gram_(i, j)) && (n_ > 0 || gram_(i, j) == 0.0);
    return ok ? nullptr : "regression sums do not match the returns told";
}

} // namespace libnpgpe
