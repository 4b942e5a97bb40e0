#include "core/noise_safeguard.hpp"

#include <cmath>

namespace libnpgpe {

double NoiseSafeguard::multiple(std::size_t n) noexcept
{
    // Cornish-Fisher expansion of the t quantile in 1/nu (Abramowitz & Stegun
    // 26.7.5), nu = n - 1; within 3 % of the exact quantile from nu = 3 and
    // below it for nu = 1, 2 (where the floor matters least: a batch that small
    // is bounded by the radius).
    constexpr double z = 1.959963984540054;
    const double nu = static_cast<double>(n > 1 ? n - 1 : 1);
    const double z3 = z * z * z, z5 = z3 * z * z;
    const double t = z + (z3 + z) / (4.0 * nu) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu);
    return stderr_multiple * t / z;
}

bool NoiseSafeguard::informative(const Eigen::VectorXd &g, const Eigen::VectorXd &se) noexcept
{
    double t2 = 0.0;
    for (Eigen::Index i = 0; i < g.size(); ++i) {
        if (g[i] == 0.0)
            continue;
        if (!(se[i] > 0.0))
            return true;
        const double r = g[i] / se[i];
        t2 += r * r;
    }
    return t2 > static_cast<double>(g.size());
}

double NoiseSafeguard::fraction(const Eigen::VectorXd &delta, const Eigen::VectorXd &sigma) noexcept
{
    // Scaled by the largest ratio first, so that the norm cannot overflow.
    double big = 0.0;
    for (Eigen::Index i = 0; i < delta.size(); ++i)
        big = std::fmax(big, std::fabs(delta[i] / sigma[i]));
    if (!(big > 0.0) || !std::isfinite(big))
        return big > 0.0 ? 0.0 : 1.0;
    double s = 0.0;
    for (Eigen::Index i = 0; i < delta.size(); ++i) {
        const double r = delta[i] / sigma[i] / big;
        s += r * r;
    }
    const double length = big * std::sqrt(s);
    const double limit = radius * std::sqrt(static_cast<double>(delta.size()));
    return length > limit ? limit / length : 1.0;
}

} // namespace libnpgpe
