#include "core/noise_safeguard.hpp"

#include <cmath>

#include <gsl/gsl_cdf.h>

namespace libnpgpe {

double NoiseSafeguard::multiple(std::size_t n, std::size_t dim) noexcept
{
    // Sidak: each of dim curvatures at level 1 - confidence^(1/dim), so that
    // all of them lie within their bands with probability `confidence`.
    const double d = static_cast<double>(dim > 0 ? dim : 1);
    const double alpha = -std::expm1(std::log(confidence) / d);
    const double nu = static_cast<double>(n > 1 ? n - 1 : 1);
    // Rounded to 24 significant bits: the quantile goes through libm (log,
    // exp, lgamma), whose last bits differ between platforms, and the same
    // seed must give the same step everywhere.
    int e = 0;
    const double f = std::frexp(gsl_cdf_tdist_Pinv(1.0 - 0.5 * alpha, nu), &e);
    return std::ldexp(std::round(std::ldexp(f, 24)), e - 24);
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
