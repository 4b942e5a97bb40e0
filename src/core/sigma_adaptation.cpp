#include "core/sigma_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace libnpgpe {

void SigmaAdaptation::update(const Eigen::VectorXd &step, const Eigen::VectorXd &sigma0,
                             const Eigen::VectorXd &noise_floor, const Eigen::VectorXd &narrowest,
                             double abs_lo, double abs_hi, Eigen::VectorXd &sigma) noexcept
{
    const Eigen::Index d = sigma.size();
    double length = 0.0;
    for (Eigen::Index i = 0; i < d; ++i)
        length += (step[i] / sigma[i]) * (step[i] / sigma[i]);
    length = std::sqrt(length / static_cast<double>(d));
    for (Eigen::Index i = 0; i < d; ++i) {
        const double factor = std::clamp(length / target, std::min(std::max(0.5, narrowest[i]), 2.0), 2.0);
        const double top = std::min(sigma0[i] * hi, abs_hi);
        const double bottom = std::min(std::max({sigma0[i] * lo, abs_lo, noise_floor[i]}), top);
        sigma[i] = std::clamp(sigma[i] * factor, bottom, top);
    }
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

void SigmaAdaptation::noise_floor(double s, const Eigen::VectorXd &factor, const Eigen::VectorXd &sigma0,
                                  Eigen::VectorXd &floor) noexcept
{
    for (Eigen::Index i = 0; i < floor.size(); ++i)
        floor[i] = s > 0.0 ? std::min(std::sqrt(s * factor[i]), sigma0[i]) : 0.0;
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
