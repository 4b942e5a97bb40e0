// Step length along an ascent direction Delta from the mean, chosen from
// evaluations of candidate means mu + t Delta that the host makes through the
// ask/tell loop. The unit (Newton) step is tried first; while it satisfies the
// sufficient-increase (Armijo) condition
//   f(t) >= f(0) + c1 t g^T Delta
// and improves, the step doubles (up to max_t); otherwise it shortens until
// the condition holds (down to min_t): to the peak of the parabola through
// f(0), the slope and f(t), within [t/10, t/2], when the returns are known
// exact, else to t/2. A step that does not improve on f(0) is
// never accepted: the mean then stays where it is. A caller may end the
// search for exact returns after a number of shortened steps: the candidates
// it evaluated are then data for a new model (under sample reuse), where
// shortening along the old model's direction only uses them along one line.
#pragma once

#include <cmath>
#include <cstddef>

namespace libnpgpe {

class LineSearch {
public:
    static constexpr double c1 = 1e-4, max_t = 16.0, min_t = 1.0 / 64.0;
    // Each shortening at least halves t, from 1 down to min_t = 2^-6.
    static constexpr std::size_t max_shortened = 6;

    // slope = g^T Delta > 0; f0 the value at t = 0 if known (from the step
    // accepted before), else it is evaluated in the first phase.
    void start(double slope, bool f0_known, double f0) noexcept;

    // The step lengths whose values the next phase asks for (1 or 2).
    std::size_t candidates() const noexcept { return count_; }
    double candidate(std::size_t k) const noexcept { return t_[k]; }

    // Takes the values of the candidates, `exact` if the returns are known
    // to carry no noise; true when the search is over. For exact returns a
    // search that has tried `shortenings` shortened steps, none acceptable,
    // ends without a step (0: shortening goes on down to min_t).
    bool observe(const double *values, bool exact, std::size_t shortenings) noexcept;

    double accepted_t() const noexcept { return best_t_; }
    double accepted_value() const noexcept { return best_f_; }

    template <class Io>
    void fields(Io &io)
    {
        io.f64("slope", slope_);
        io.f64("f0", f0_);
        io.f64("t_0", t_[0]);
        io.f64("t_1", t_[1]);
        io.count("count", count_);
        io.small_enum("mode", mode_, backtracking);
        io.f64("best_t", best_t_);
        io.f64("best_f", best_f_);
    }
    // Version 6 on: the shortened steps this search has evaluated.
    template <class Io>
    void shortening_fields(Io &io)
    {
        io.count("shortened", shortened_);
    }
    // A candidate's t lies in [0, 2 max_t], an accepted one in [0, max_t].
    const char *check() const noexcept
    {
        const auto in = [](double x, double lo, double hi) { return x >= lo && x <= hi; };
        const bool ok = std::isfinite(slope_) && std::isfinite(f0_) && std::isfinite(best_f_) &&
                        in(t_[0], 0.0, 2.0 * max_t) && in(t_[1], 0.0, 2.0 * max_t) && count_ <= 2 &&
                        in(best_t_, 0.0, max_t) && shortened_ <= (mode_ == backtracking ? max_shortened : 0);
        return ok ? nullptr : "line search state out of range";
    }

private:
    enum Mode : int { first = 0, expanding = 1, backtracking = 2 };
    double shorter(double t, double f, bool exact) const noexcept;
    bool sufficient(double t, double f) const noexcept { return f > f0_ && f >= f0_ + c1 * t * slope_; }

    double slope_ = 0.0, f0_ = 0.0;
    double t_[2] = {0.0, 0.0};
    std::size_t count_ = 0;
    int mode_ = first;
    double best_t_ = 0.0, best_f_ = 0.0;
    std::size_t shortened_ = 0;
};

} // namespace libnpgpe
