#include "core/estimator.hpp"

#include <cfloat>
#include <cmath>
#include <limits>

#include "core/sigma_adaptation.hpp"

namespace libnpgpe {

namespace {

// Too few reused samples for the least-squares fit: they are interpolated by
// the least Frobenius norm change of the last Hessian, while no noise has
// been seen (under noise an interpolant fits the noise, and only an
// overdetermined fit estimates it). The prior of that fit, or null.
const Eigen::MatrixXd *interpolation_prior(const EstimatorInputs &in) noexcept
{
    return in.ring.capacity() > 0 && in.prior_hessian && !(in.noise.sd() > 0.0) ? in.prior_hessian : nullptr;
}

// The residuals of a fit hold the misfit of the quadratic model besides the
// noise, and misfit is no noise: where the replicates (noise alone) have at
// most a quarter of the residual variance, the misfit dominates and their
// sd, not the residuals', sets the standard errors the step sees; else
// +infinity (the residuals do: without misfit the smaller of two estimates
// of one noise would understate it).
double noise_alone(const EstimatorInputs &in) noexcept
{
    constexpr double misfit_dominates = 0.5; // the replicates' sd over the residuals'
    const double s = in.noise.sd();
    return in.noise.replicated() && s <= misfit_dominates * in.regr.noise_sd() ? s
                                                                                : std::numeric_limits<double>::infinity();
}

class ScoreEstimate final : public Estimator {
public:
    Result estimate(EstimatorInputs &in, Estimate &out) const noexcept override
    {
        out.b_grad = in.grad.estimate(in.gradient_baseline, in.split, in.out.grad);
        in.grad.standard_errors(in.gradient_baseline, in.split, in.out.grad_se);
        out.e_grad = in.grad.exponent();
        if (in.hessian) {
            out.b_hess = in.hess.estimate(in.hessian_baseline, in.split, in.out.hess);
            in.hess.standard_errors(in.hessian_baseline, in.split, in.out.hess_se);
            out.e_hess = in.hess.exponent();
        }
        return Result::ok;
    }
};

const ScoreEstimate score;

class RegressionEstimate final : public Estimator {
public:
    Result estimate(EstimatorInputs &in, Estimate &out) const noexcept override
    {
        double c = 0.0;
        if (fit(in, c)) {
            out.e_grad = out.e_hess = in.regr.exponent();
            out.b_grad = out.b_hess = c;
            out.regression = true;
            return Result::ok;
        }
        if (in.ring.capacity() > 0)
            return Result::more_samples; // the samples stay in the ring
        out.flags |= NPGPE_FLAG_SCORE_FALLBACK;
        return score.estimate(in, out); // from the same samples
    }

private:
    static bool interpolate(EstimatorInputs &in, double &c) noexcept
    {
        const Eigen::MatrixXd *prior = interpolation_prior(in);
        return prior && in.regr.interpolate(in.ring, in.dist, *prior, in.out.grad, in.out.hess,
                                            c) == RegressionEstimator::Fit::ok;
    }

    // The fit, from the ring under sample reuse; on success it updates the
    // noise estimate and the curvature that sets the noise floor of sigma.
    static bool fit(EstimatorInputs &in, double &c) noexcept
    {
        const bool reuse = in.ring.capacity() > 0;
        WorkBudget all = WorkBudget::unlimited(); // what the engine's divided step left
        prepare_regression(in, all);
        const bool fitted = in.regr.estimate(in.dist, in.out.grad, in.out.hess, c) == RegressionEstimator::Fit::ok;
        if (!fitted && !(reuse && interpolate(in, c)))
            return false;
        if (fitted) { // an interpolant has no residuals: it tells nothing of the noise
            if (reuse) // exact residuals: the normal equations' RSS cancels to rounding near convergence
                in.regr.residuals_from(in.ring, in.dist);
            // Residuals at the rounding level of the returns are no noise.
            const double sd = in.regr.noise_sd(), resolution = 64.0 * DBL_EPSILON * std::fabs(c);
            in.noise.observe_residuals(sd > resolution ? sd : 0.0, in.regr.residual_dof());
        }
        // sigma's noise floor takes the curvature at the low end of its
        // interval, and the misfit is an error of the curvature too: it
        // widens that interval; the step's safeguard sees the noise alone.
        in.regr.standard_errors(in.dist, in.out.grad_se, in.out.hess_se);
        SigmaAdaptation::floor_factor(in.out.hess, in.out.hess_se, in.regr.exponent(), in.floor_factor);
        const double noise = noise_alone(in);
        if (noise < std::numeric_limits<double>::infinity())
            in.regr.standard_errors(in.dist, in.out.grad_se, in.out.hess_se, noise);
        return true;
    }
};

const RegressionEstimate regression;

} // namespace

bool prepare_regression(EstimatorInputs &in, WorkBudget &budget) noexcept
{
    in.regr.set_repeat_weight(in.noise.repeat_weight());
    // Exact returns stay exact where the radius ends: rather than wait for
    // new samples near the mean, a fit from the ring takes the 3d + 2
    // nearest to it, out to twice the radius, as BOBYQA's model keeps its
    // 2d + 1 points at whatever distance its steps have left them.
    in.regr.set_nearest(in.noise.exact() ? 3 * static_cast<std::size_t>(in.dist.mu.size()) + 2 : 0);
    return in.regr.prepare(in.ring.capacity() > 0, in.ring, in.dist, in.reuse_radius, interpolation_prior(in), budget);
}

const Estimator &estimator(npgpe_estimator e) noexcept
{
    if (e == NPGPE_ESTIMATOR_REGRESSION)
        return regression;
    return score;
}

} // namespace libnpgpe
