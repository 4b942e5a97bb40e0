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

private:
    friend class Checkpoint;
    double radius_ = std::numeric_limits<double>::infinity();
    double tried_ = 1.0, length_ = 0.0;
};

} // namespace libnpgpe
