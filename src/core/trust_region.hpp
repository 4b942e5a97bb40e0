// Step length for noisy returns: the Newton step, cut to a trust radius
// (measured in the standardized metric |Delta ./ sigma|), is compared with the
// current mean, both evaluated afresh in the same phase. With the modified
// (negative definite) Hessian H', the quadratic model predicts the increase
//   pred = g^T s + 1/2 s^T H' s  (> 0),
// and rho = (f(s) - f(0)) / pred decides: rho > eta accepts the step;
// rho < 1/4 shrinks the radius to a quarter of the step; rho > 3/4 at the
// boundary doubles it. The first step is the full Newton step, whose length
// then becomes the radius.
#pragma once

#include <cmath>
#include <limits>

namespace libnpgpe {

class TrustRegion {
public:
    static constexpr double eta = 0.1;

    // newton_length = |Delta ./ sigma|; returns the fraction s in (0, 1] of
    // Delta to try.
    double start(double newton_length) noexcept;

    // predicted = the model's increase for the tried fraction; f0, f1 the
    // values at the mean and at the step. Returns the accepted fraction (0:
    // rejected) and updates the radius.
    double observe(double predicted, double f0, double f1) noexcept;

    double radius() const noexcept { return radius_; }

    template <class Io>
    void fields(Io &io)
    {
        io.f64("radius", radius_);
        io.f64("tried", tried_);
        io.f64("length", length_);
    }
    // A plain 2-norm of |Delta ./ sigma| overflows beyond ~1e154: a tried
    // fraction of 0 and a length of +inf or NaN (0 * inf) are then reachable
    // and harmless (the step is rejected, the radius restarts). A zero Newton
    // step makes a zero radius until the phase ends.
    const char *check() const noexcept
    {
        const bool ok = radius_ >= 0.0 && tried_ >= 0.0 && tried_ <= 1.0 && !(length_ < 0.0);
        return ok ? nullptr : "trust region state out of range";
    }

private:
    double radius_ = std::numeric_limits<double>::infinity();
    double tried_ = 1.0, length_ = 0.0;
};

} // namespace libnpgpe
