#include "core/sigma_adaptation.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

void SigmaAdaptation::update(const Eigen::VectorXd &step, const Eigen::VectorXd &sigma0, double abs_lo,
                             double abs_hi, Eigen::VectorXd &sigma) noexcept
{
    const Eigen::Index d = sigma.size();
    double length = 0.0;
    for (Eigen::Index i = 0; i < d; ++i)
        length += (step[i] / sigma[i]) * (step[i] / sigma[i]);
    length = std::sqrt(length / static_cast<double>(d));
    const double factor = std::clamp(length / target, 0.5, 2.0);
    for (Eigen::Index i = 0; i < d; ++i)
        sigma[i] = std::clamp(sigma[i] * factor, std::max(sigma0[i] * lo, abs_lo),
                              std::min(sigma0[i] * hi, abs_hi));
}

} // namespace libnpgpe
