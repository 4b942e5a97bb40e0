#include "core/line_search.hpp"

namespace libnpgpe {

void LineSearch::start(double slope, bool f0_known, double f0) noexcept
{
    slope_ = slope;
    f0_ = f0;
    mode_ = first;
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

bool LineSearch::observe(const double *values) noexcept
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
            t_[0] = 0.5 * t;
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
        if (sufficient(t, f)) {
            best_t_ = t, best_f_ = f;
            return true;
        }
        if (0.5 * t >= min_t) {
            t_[0] = 0.5 * t;
            return false;
        }
        return true; // no acceptable step: best_t_ stays 0
    }
    return true;
}

} // namespace libnpgpe
