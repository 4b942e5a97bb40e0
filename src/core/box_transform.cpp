#include "core/box_transform.hpp"

#include <algorithm>
#include <cfloat>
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

// al = min((upper - lower)/2, (1 + |bound|)/20), as pycma's BoundTransform,
// with the halves taken first (upper - lower may exceed the double range) and
// never so wide that bound -/+ al leaves it.
double BoxTransform::margin(double lo, double hi, double bound) noexcept
{
    if (!std::isfinite(bound))
        return 0.0;
    const double al = std::min(0.5 * hi - 0.5 * lo, (1.0 + std::fabs(bound)) / 20.0);
    return std::min(al, DBL_MAX - std::fabs(bound));
}

namespace {

// d^2 / (4 a) for 0 <= d <= 2 a, as d (d / (4 a)) where d^2 overflows (the
// same bits otherwise).
double quadratic(double d, double a) noexcept
{
    const double dd = d * d;
    return std::isfinite(dd) ? dd / (4.0 * a) : d * (d / (4.0 * a));
}

// sqrt(a e), as sqrt(a) sqrt(e) where a e overflows.
double root_of_product(double a, double e) noexcept
{
    const double p = a * e;
    return std::isfinite(p) ? std::sqrt(p) : std::sqrt(a) * std::sqrt(e);
}

// The mirror image 2 m - u of u about m, or the largest double of its sign
// where it lies beyond the double range.
double mirror(double m, double u) noexcept
{
    const double v = 2.0 * m - u;
    if (std::isfinite(v))
        return v;
    const double w = m + (m - u); // 2 m alone may overflow
    return std::isfinite(w) ? w : std::copysign(DBL_MAX, w);
}

// u folded into [a, b] by mirror images about its ends (period 2 (b - a)),
// in quarter units where the period or u - a would overflow (scaling by a
// power of two is exact, so the plain units give the same bits as before).
double fold(double u, double a, double b) noexcept
{
    const double k = std::isfinite(2.0 * (b - a)) && std::isfinite(u - a) ? 1.0 : 0.25;
    const double ka = k * a, period = 2.0 * (k * b - ka);
    double v = std::fmod(k * u - ka, period);
    if (v < 0.0)
        v += period;
    return (v > 0.5 * period ? ka + period - v : ka + v) / k;
}

} // namespace

double BoxTransform::map1(double u, double lo, double hi) noexcept
{
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (lo == hi)
        return lo;
    const double al = margin(lo, hi, lo), au = margin(lo, hi, hi);
    // Fold u into [lo - al, hi + au]: mirror images about its ends.
    if (has_lo && has_hi && (u < lo - al || u > hi + au)) // (exact inside)
        u = fold(u, lo - al, hi + au);
    else if (has_lo && u < lo - al)
        u = mirror(lo - al, u);
    else if (has_hi && u > hi + au)
        u = mirror(hi + au, u);
    double x = u;
    if (has_lo && u < lo + al)
        x = lo + quadratic(u - (lo - al), al);
    else if (has_hi && u > hi - au)
        x = hi - quadratic(u - (hi + au), au);
    return std::min(std::max(x, lo), hi); // against rounding at the bounds
}

double BoxTransform::unmap1(double x, double lo, double hi) noexcept
{
    if (lo == hi)
        return lo;
    const double al = margin(lo, hi, lo), au = margin(lo, hi, hi);
    if (std::isfinite(lo) && x < lo + al)
        return lo - al + 2.0 * root_of_product(al, x - lo);
    if (std::isfinite(hi) && x > hi - au)
        return hi + au - 2.0 * root_of_product(au, hi - x);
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
