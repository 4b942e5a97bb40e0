#include "core/box_transform.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

long BoxTransform::first_invalid(std::size_t dim, const double *lower, const double *upper) noexcept
{
    for (std::size_t i = 0; i < dim; ++i) {
        const double lo = lower ? lower[i] : -INFINITY, hi = upper ? upper[i] : INFINITY;
        if (std::isnan(lo) || std::isnan(hi) || lo > hi || lo == INFINITY || hi == -INFINITY)
            return static_cast<long>(i);
    }
    return -1;
}

void BoxTransform::set(std::size_t dim, const double *lower, const double *upper)
{
    const Eigen::Index d = static_cast<Eigen::Index>(dim);
    lower_.resize(d);
    upper_.resize(d);
    active_ = false;
    for (Eigen::Index i = 0; i < d; ++i) {
        lower_[i] = lower ? lower[i] : -INFINITY;
        upper_[i] = upper ? upper[i] : INFINITY;
        active_ = active_ || std::isfinite(lower_[i]) || std::isfinite(upper_[i]);
    }
}

// al = min((upper - lower)/2, (1 + |bound|)/20), as pycma's BoundTransform.
double BoxTransform::margin(double lo, double hi, double bound) noexcept
{
    if (!std::isfinite(bound))
        return 0.0;
    return std::min(0.5 * (hi - lo), (1.0 + std::fabs(bound)) / 20.0);
}

double BoxTransform::map1(double u, double lo, double hi) noexcept
{
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (lo == hi)
        return lo;
    const double al = margin(lo, hi, lo), au = margin(lo, hi, hi);
    // Fold u into [lo - al, hi + au]: mirror images about its ends.
    if (has_lo && has_hi && (u < lo - al || u > hi + au)) { // (exact inside)
        const double a = lo - al, period = 2.0 * (hi + au - a);
        double v = std::fmod(u - a, period);
        if (v < 0.0)
            v += period;
        u = v > 0.5 * period ? a + period - v : a + v;
    } else if (has_lo && u < lo - al) {
        u = 2.0 * (lo - al) - u;
    } else if (has_hi && u > hi + au) {
        u = 2.0 * (hi + au) - u;
    }
    double x = u;
    if (has_lo && u < lo + al)
        x = lo + (u - (lo - al)) * (u - (lo - al)) / (4.0 * al);
    else if (has_hi && u > hi - au)
        x = hi - (u - (hi + au)) * (u - (hi + au)) / (4.0 * au);
    return std::min(std::max(x, lo), hi); // against rounding at the bounds
}

double BoxTransform::unmap1(double x, double lo, double hi) noexcept
{
    if (lo == hi)
        return lo;
    const double al = margin(lo, hi, lo), au = margin(lo, hi, hi);
    if (std::isfinite(lo) && x < lo + al)
        return lo - al + 2.0 * std::sqrt(al * (x - lo));
    if (std::isfinite(hi) && x > hi - au)
        return hi + au - 2.0 * std::sqrt(au * (hi - x));
    return x;
}

void BoxTransform::map(double *x) const noexcept
{
    if (!active_)
        return;
    for (Eigen::Index i = 0; i < lower_.size(); ++i)
        x[i] = map1(x[i], lower_[i], upper_[i]);
}

void BoxTransform::unmap(double *x) const noexcept
{
    if (!active_)
        return;
    for (Eigen::Index i = 0; i < lower_.size(); ++i)
        x[i] = unmap1(x[i], lower_[i], upper_[i]);
}

bool BoxTransform::contains(const double *x) const noexcept
{
    for (Eigen::Index i = 0; i < lower_.size(); ++i)
        if (!(x[i] >= lower_[i] && x[i] <= upper_[i]))
            return false;
    return true;
}

} // namespace libnpgpe
