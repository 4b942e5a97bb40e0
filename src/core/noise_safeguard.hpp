// The statistical rules of the noise-aware Newton step (npgpe_set_safeguard,
// NPGPE_SAFEGUARD_NOISE): how many standard errors an estimate must clear to
// be trusted, whether a gradient estimate carries any information, and the
// radius, in units of sigma, beyond which the local model of the samples is
// not followed.
//
// References: Nocedal & Wright, Numerical Optimization (2006), ch. 3.4
// (modified Newton) and ch. 4 (trust regions); Byrd, Chin, Nocedal & Wu,
// Sample size selection in optimization methods for machine learning, Math.
// Program. 134 (2012) (a gradient is used once its norm clears its sampling
// error); Levenberg-Marquardt damping, here by the estimate's own noise.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace libnpgpe {

struct NoiseSafeguard {
    // Curvatures are raised to this many standard errors of their estimate.
    static constexpr double stderr_multiple = 2.0;
    // Steps are cut to this many sigma per sqrt(dim): |Delta ./ sigma| <= radius * sqrt(d).
    static constexpr double radius = 20.0;

    // stderr_multiple times the ratio of the two-sided 95 % quantiles of
    // Student's t with n - 1 degrees of freedom and of the normal: a standard
    // error estimated from few samples is itself uncertain. n >= 2.
    static double multiple(std::size_t n) noexcept;

    // Whether g clears its noise: sum (g_i / se_i)^2 > dim, the expected
    // value of that sum if the true gradient were zero. An entry with se_i = 0
    // counts as informative when g_i != 0. se must be finite.
    static bool informative(const Eigen::VectorXd &g, const Eigen::VectorXd &se) noexcept;

    // The factor in (0, 1] that brings |delta ./ sigma| within radius * sqrt(d).
    static double fraction(const Eigen::VectorXd &delta, const Eigen::VectorXd &sigma) noexcept;
};

} // namespace libnpgpe
