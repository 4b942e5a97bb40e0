// Adaptive exploration: after each iteration, sigma follows the length of the
// step the mean took, measured in units of sigma,
//   L = |Delta mu ./ sigma| / sqrt(d),
// sigma <- sigma * clamp(L / target, 1/2, 2), within [sigma0 * lo, sigma0 * hi]
// (and the engine's absolute bounds), and never below the noise floor: the
// sigma_i at which the curvature signal 1/2 |H_ii| sigma_i^2 of a sample
// equals the noise sd s, sqrt(2 s / |H_ii|), or under antithetic pairs the
// signal |H_ii| sigma_i^2 of a pair's sum its noise sqrt(2) s,
// sqrt(sqrt(2) s / |H_ii|) (noise_floor(); the engine computes it from the
// regression fit; zeros when unknown). Below it the fitted curvature is
// noise and the Newton step with it.
// Near the optimum the Newton steps shrink and so does sigma, so that the
// smoothing of J by the search distribution vanishes at convergence; long
// steps never widen sigma beyond sigma0 (hi = 1): growing after each long
// step took samples of the 2x2 LQR into unstable gains, where runs diverged
// (batches without information widen it further, to wide sigma0: widen()).
// Nor does sigma_i narrow below what its curvature estimate can bear: the
// standard error of a score or regression estimate of H_ii grows at most as
// sigma_i^-2 when sigma_i narrows (the return noise divided by sigma^2), so a
// factor f keeps |H_ii| >= 2 SE(H_ii) only while f >= sqrt(2 SE / |H_ii|).
// That is the lower end of the factor's clamp (and where the curvature is
// already lost in its noise, sigma widens back towards sigma0): far from the
// optimum, where short steps come from noisy estimates rather than from
// being close, narrowing would only make the next estimates noisier.
//
// Shaped by the Hessian (NPGPE_OPTION_SIGMA_SHAPE, shape()): after the rule
// above, each sigma_i moves half way (in log) towards the shape sigma_i
// proportional to |H_ii|^(-1/2), the diagonal of (-H)^-1 up to scale, at
// which every coordinate's curvature signal 1/2 |H_ii| sigma_i^2 is the
// same, as CMA-ES's covariance learns the inverse Hessian. A single
// sigma0 for parameters of different scales then no longer leaves the flat
// ones with no curvature signal and the steep ones with a misfitting model.
// The shape changes the ratios alone: the geometric mean of
// sigma_i / sigma0_i stays at most hi, each sigma_i within [its lower
// bound, shape_hi sigma0_i], so that it never diverges.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace libnpgpe {

struct SigmaAdaptation {
    static constexpr double target = 1.0, lo = 1e-3, hi = 1.0;
    // The widest sigma batches without information reach, in units of sigma0.
    static constexpr double wide = 10.0;
    // The widest a sigma_i shaped by the Hessian grows, in units of sigma0_i.
    static constexpr double shape_hi = 100.0;

    // The lower bound of sigma_i before its noise floor: sigma0_i lo, and
    // no less than the engine's absolute bound abs_lo.
    static double lowest(double sigma0, double abs_lo) noexcept { return std::max(sigma0 * lo, abs_lo); }

    // L = |step ./ sigma| / sqrt(d), the length of a step (a vector or a
    // vector expression, read coefficient by coefficient) in units of sigma,
    // which update() steers towards target.
    template <class Step>
    static double length(const Step &step, const Eigen::VectorXd &sigma) noexcept
    {
        double sum = 0.0;
        for (Eigen::Index i = 0; i < sigma.size(); ++i)
            sum += (step[i] / sigma[i]) * (step[i] / sigma[i]);
        return std::sqrt(sum / static_cast<double>(sigma.size()));
    }

    // Adapts sigma in place; sigma0 the initial sigma, noise_floor the
    // lower bound of each sigma_i the noise sets (capped at sigma0 * hi),
    // narrowest the smallest factor each sigma_i may take (shrink_limit()),
    // top the widest sigma_i in units of sigma0_i (hi, or shape_hi when
    // shape() follows).
    static void update(const Eigen::VectorXd &step, const Eigen::VectorXd &sigma0,
                       const Eigen::VectorXd &noise_floor, const Eigen::VectorXd &narrowest,
                       double abs_lo, double abs_hi, double top, Eigen::VectorXd &sigma) noexcept;

    // After update(top = shape_hi): each sigma_i whose curvature is known,
    // |H_ii| > 2 SE(H_ii) (H and its standard errors in the same units),
    // times clamp((g / (|H_ii| sigma_i^2))^(1/4), 1/2, 2), g the geometric
    // mean of |H_jj| sigma_j^2 over those coordinates (none changes with
    // fewer than two); then all of sigma scaled down so that the geometric
    // mean of sigma_i / sigma0_i is at most hi; then each sigma_i clamped
    // to the bounds of update (top = shape_hi).
    static void shape(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se, const Eigen::VectorXd &sigma0,
                      const Eigen::VectorXd &noise_floor, double abs_lo, double abs_hi,
                      Eigen::VectorXd &sigma) noexcept;

    // After a batch whose estimates carried no information under noise
    // (NPGPE_FLAG_NO_INFORMATION): sigma doubles, up to wide * sigma0 (and
    // abs_hi), and never narrows. The signal such a batch lacked grows with
    // sigma (the gradient's as sigma, the curvature's as sigma^2) while the
    // noise does not; narrowing, as a zero step would, only drowns it
    // further. The next step that adapts sigma (update) brings it back
    // within sigma0 * hi.
    static void widen(const Eigen::VectorXd &sigma0, double abs_hi, Eigen::VectorXd &sigma) noexcept;

    // narrowest_i = sqrt(2 SE(H_ii) / |H_ii|) for a Hessian estimate and its
    // standard errors in the same units: 0 where the standard error is zero
    // or unknown (not finite), +inf where H_ii = 0 with a nonzero error.
    static void shrink_limit(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se,
                             Eigen::VectorXd &narrowest) noexcept;

    // floor_i = min(sqrt(c s factor_i), sigma0_i) (0 where s = 0): the noise
    // floor for the noise sd s, factor_i = 2 / |H_ii| (+inf where H_ii = 0).
    // c = 1 for single samples: at the floor a sample's curvature signal
    // 1/2 |H_ii| sigma_i^2 equals s. c = 1/sqrt(2) for antithetic pairs
    // (pairs), which see the curvature in the pair's sum
    // R(mu + sigma z) + R(mu - sigma z) = 2 R(mu) + z^T diag(sigma) H diag(sigma) z:
    // at the floor its signal |H_ii| sigma_i^2 (z_i^2 = 1) equals the sum's
    // noise sd sqrt(2) s.
    static void noise_floor(double s, bool pairs, const Eigen::VectorXd &factor, const Eigen::VectorXd &sigma0,
                            Eigen::VectorXd &floor) noexcept;
    // factor_i = 2 / max(|H_ii| - 2 SE(H_ii), 0) of the Hessian estimate H * 2^e
    // and its standard errors (same scale): the curvature is taken at the low
    // end of its confidence interval, so that a noisy fit that overstates it
    // cannot lower the floor (+inf where it may be zero).
    static void floor_factor(const Eigen::MatrixXd &hess, const Eigen::MatrixXd &hess_se, int e,
                             Eigen::VectorXd &factor) noexcept;
};

} // namespace libnpgpe
