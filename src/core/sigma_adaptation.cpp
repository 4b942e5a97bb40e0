#include "core/sigma_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace libnpgpe {

namespace {

// sigma_i within [max(sigma0_i lo, abs_lo, floor_i), min(sigma0_i top, abs_hi)]
// (the upper bound wins where they cross).
double bounded(double sigma, double sigma0, double floor, double abs_lo, double abs_hi, double top) noexcept
{
    const double high = std::min(sigma0 * top, abs_hi);
    const double low = std::min(std::max(SigmaAdaptation::lowest(sigma0, abs_lo), floor), high);
    return std::clamp(sigma, low, high);
}

// Whether the curvature estimate h is clear of its standard error se.
bool curvature_known(double h, double se) noexcept
{
    return std::isfinite(h) && std::isfinite(se) && std::fabs(h) > 2.0 * se;
}

} // namespace

void SigmaAdaptation::update(const Eigen::VectorXd &step, const Eigen::VectorXd &sigma0,
                             const Eigen::VectorXd &noise_floor, const Eigen::VectorXd &narrowest,
                             double abs_lo, double abs_hi, double top, Eigen::VectorXd &sigma) noexcept
{
    const double l = length(step, sigma);
    for (Eigen::Index i = 0; i < sigma.size(); ++i) {
        const double factor = std::clamp(l / target, std::min(std::max(0.5, narrowest[i]), 2.0), 2.0);
        sigma[i] = bounded(sigma[i] * factor, sigma0[i], noise_floor[i], abs_lo, abs_hi, top);
    }
}

void SigmaAdaptation::shape(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se, const Eigen::VectorXd &sigma0,
                            const Eigen::VectorXd &noise_floor, double abs_lo, double abs_hi,
                            Eigen::VectorXd &sigma) noexcept
{
    const Eigen::Index d = sigma.size();
    double log_sum = 0.0; // of |H_ii| sigma_i^2 over the known curvatures
    Eigen::Index known = 0;
    for (Eigen::Index i = 0; i < d; ++i)
        if (curvature_known(hess(i, i), hess_se(i, i))) {
            log_sum += std::log(std::fabs(hess(i, i))) + 2.0 * std::log(sigma[i]);
            ++known;
        }
    if (known >= 2) {
        const double log_g = log_sum / static_cast<double>(known);
        for (Eigen::Index i = 0; i < d; ++i)
            if (curvature_known(hess(i, i), hess_se(i, i))) {
                const double log_c = std::log(std::fabs(hess(i, i))) + 2.0 * std::log(sigma[i]);
                sigma[i] *= std::clamp(std::exp(0.25 * (log_g - log_c)), 0.5, 2.0);
            }
    }
    double log_mean = 0.0; // of sigma_i / sigma0_i
    for (Eigen::Index i = 0; i < d; ++i)
        log_mean += std::log(sigma[i] / sigma0[i]);
    const double excess = log_mean / static_cast<double>(d) - std::log(hi);
    for (Eigen::Index i = 0; i < d; ++i)
        sigma[i] = bounded(excess > 0.0 ? sigma[i] * std::exp(-excess) : sigma[i], sigma0[i], noise_floor[i],
                           abs_lo, abs_hi, shape_hi);
}

void SigmaAdaptation::widen(const Eigen::VectorXd &sigma0, double abs_hi, Eigen::VectorXd &sigma) noexcept
{
    for (Eigen::Index i = 0; i < sigma.size(); ++i)
        sigma[i] = std::max(sigma[i], std::min({2.0 * sigma[i], wide * sigma0[i], abs_hi}));
}

void SigmaAdaptation::shrink_limit(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se,
                                   Eigen::VectorXd &narrowest) noexcept
{
    for (Eigen::Index i = 0; i < narrowest.size(); ++i) {
        const double se = hess_se(i, i), h = std::fabs(hess(i, i));
        narrowest[i] = !(se > 0.0) || !std::isfinite(se) ? 0.0
                       : h > 0.0 ? std::sqrt(2.0 * se / h) : std::numeric_limits<double>::infinity();
    }
}

void SigmaAdaptation::noise_floor(double s, bool pairs, const Eigen::VectorXd &factor, const Eigen::VectorXd &sigma0,
                                  Eigen::VectorXd &floor) noexcept
{
    const double c = pairs ? std::sqrt(0.5) : 1.0;
    for (Eigen::Index i = 0; i < floor.size(); ++i)
        floor[i] = s > 0.0 ? std::min(std::sqrt(c * s * factor[i]), sigma0[i]) : 0.0;
}

void SigmaAdaptation::floor_factor(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se, int e,
                                   Eigen::VectorXd &factor) noexcept
{
    for (Eigen::Index i = 0; i < factor.size(); ++i) {
        const double low = std::fabs(hess(i, i)) - 2.0 * hess_se(i, i);
        factor[i] = low > 0.0 ? 2.0 / std::ldexp(low, e) : std::numeric_limits<double>::infinity();
    }
}

} // namespace libnpgpe
