// Adaptive exploration: after each iteration, sigma follows the length of the
// step the mean took, measured in units of sigma,
//   L = |Delta mu ./ sigma| / sqrt(d),
// sigma <- sigma * clamp(L / target, 1/2, 2), within [sigma0 * lo, sigma0 * hi]
// (and the engine's absolute bounds).
// Far from the optimum the steps are long and sigma widens (which also cuts
// the variance of the score-function Hessian, O(1/sigma^4)); near it the
// Newton steps shrink and so does sigma, so that the smoothing of J by the
// search distribution vanishes at convergence.
#pragma once

#include <Eigen/Core>

namespace libnpgpe {

struct SigmaAdaptation {
    static constexpr double target = 1.0, lo = 1e-3, hi = 1e3;

    // Adapts sigma in place; sigma0 the initial sigma.
    static void update(const Eigen::VectorXd &step, const Eigen::VectorXd &sigma0, double abs_lo,
                       double abs_hi, Eigen::VectorXd &sigma) noexcept;
};

} // namespace libnpgpe
