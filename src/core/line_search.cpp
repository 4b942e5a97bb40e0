#include "core/line_search.hpp"

#include <algorithm>

namespace libnpgpe {

void LineSearch::start(double slope, bool f0_known, double f0) noexcept
{
    slope_ = slope;
    f0_ = f0;
    mode_ = first;
    shortened_ = 0;
    best_t_ = 0.0;
    best_f_ = f0;
    if (f0_known) {
        t_[0] = 1.0;
        count_ = 1;
    } else {
        t_[0] = 0.0;
        t_[1] = 1.0;
        count_ = 2;
    }
}

bool LineSearch::observe(const double *values, bool exact, std::size_t shortenings) noexcept
{
    if (count_ == 2) { // the first phase also measured f(0)
        f0_ = best_f_ = values[0];
        values += 1;
    }
    const double t = t_[count_ - 1], f = values[0];
    count_ = 1;
    switch (mode_) {
    case first:
        if (sufficient(t, f)) {
            best_t_ = t, best_f_ = f;
            mode_ = expanding;
            t_[0] = 2.0 * t;
        } else {
            mode_ = backtracking;
            t_[0] = shorter(t, f, exact);
        }
        return false;
    case expanding:
        if (sufficient(t, f) && f > best_f_) {
            best_t_ = t, best_f_ = f;
            if (2.0 * t <= max_t) {
                t_[0] = 2.0 * t;
                return false;
            }
        }
        return true;
    case backtracking:
        ++shortened_;
        if (sufficient(t, f)) {
            best_t_ = t, best_f_ = f;
            return true;
        }
        if (exact && shortenings > 0 && shortened_ >= shortenings)
            return true; // best_t_ stays 0
        if (t > min_t) { // the shorter step, but never below min_t
            t_[0] = std::max(shorter(t, f, exact), min_t);
            return false;
        }
        return true; // no acceptable step: best_t_ stays 0
    }
    return true;
}

// After f(t) failed the condition: half of t; for values known exact, the
// peak of the parabola q(u) = f0 + slope u - c u^2 / 2 through f(t)
// (quadratic interpolation, Nocedal & Wright 2006, Sec. 3.5), kept within
// [t/10, t/2]; the condition's failure makes c > 0 and the peak below
// t / (2 (1 - c1)). (The parabola's curvature is a difference of two values,
// which noise would set.)
double LineSearch::shorter(double t, double f, bool exact) const noexcept
{
    if (!exact)
        return 0.5 * t;
    const double c = 2.0 * (slope_ * t - (f - f0_)) / (t * t);
    const double peak = c > 0.0 ? slope_ / c : 0.5 * t;
    return std::min(std::max(peak, 0.1 * t), 0.5 * t);
}

} // namespace libnpgpe
