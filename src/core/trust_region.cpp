#include "core/trust_region.hpp"

#include <algorithm>

namespace libnpgpe {

double TrustRegion::start(double newton_length) noexcept
{
    if (!std::isfinite(radius_))
        radius_ = newton_length;
    tried_ = newton_length > radius_ ? radius_ / newton_length : 1.0;
    length_ = tried_ * newton_length;
    return tried_;
}

double TrustRegion::observe(double predicted, double f0, double f1) noexcept
{
    const double rho = predicted > 0.0 ? (f1 - f0) / predicted : -1.0;
    if (rho < 0.25)
        radius_ = 0.25 * length_;
    else if (rho > 0.75 && tried_ < 1.0)
        radius_ = 2.0 * radius_;
    if (!(radius_ > 0.0)) // a zero-length step: start again from the next Newton step
        radius_ = std::numeric_limits<double>::infinity();
    return rho > eta && f1 > f0 ? tried_ : 0.0;
}

} // namespace libnpgpe
