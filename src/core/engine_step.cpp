// The engine's step: the estimator's estimates, the update rule of the
// method (PGPE, natural, the safeguarded Newton step), then the unit step or
// the step-length search of the step control, phase by phase.
#include "core/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/estimator.hpp"

namespace libnpgpe {

namespace {

// x, or the largest double of its sign where x is infinite (a NaN counts as
// +infinity: no increase can meet it).
double saturated(double x) noexcept
{
    constexpr double max = std::numeric_limits<double>::max();
    return x < -max ? -max : (x <= max ? x : max);
}

template <class Dense>
void scale_by_power_of_two(const Dense &in, int e, Dense &out) noexcept
{
    out = in.unaryExpr([e](double x) { return std::ldexp(x, e); });
}

} // namespace

npgpe_status Engine::step(Error &err) noexcept
{
    if (told_ < phase_size())
        return err.fail(NPGPE_ESTATE, "a step needs all %zu returns of the %s; %zu told", phase_size(),
                        phase_ == sampling ? "batch" : "step-length phase", told_);
    if (phase_ == sampling && !prepare_fit())
        return NPGPE_OK; // the fit goes on at the next call
    const std::size_t before = iteration_;
    stop_.begin_step(dist_.mu, dist_.sigma);
    const npgpe_status s = phase_ == sampling ? step_sampling(err) : step_candidates(err);
    if (s == NPGPE_OK && iteration_ != before) {
        // A batch without information stayed on purpose: like a rejected step it
        // says nothing about convergence; a move to the best sample is a step.
        const unsigned stayed = NPGPE_FLAG_STEP_REJECTED | NPGPE_FLAG_NO_INFORMATION;
        stop_.end_iteration(dist_.mu, (last_.flags & stayed) != 0 && !(last_.flags & NPGPE_FLAG_MOVED_TO_BEST));
        host_mean(theta_ws_.data());
        average_.observe(theta_ws_, stop_.evaluations(), stop_.max_evaluations);
    }
    return s;
}

// Under a limit of work per call (NPGPE_OPTION_STEP_WORK), the regression
// fit's costly part runs over as many calls as it needs: true once it is
// done. The fit then finds it prepared.
bool Engine::prepare_fit() noexcept
{
    if (opt_.step_work == 0 || !newton() || opt_.estimator != NPGPE_ESTIMATOR_REGRESSION)
        return true;
    WorkBudget budget = WorkBudget::of(static_cast<double>(opt_.step_work));
    EstimatorInputs in = estimator_inputs();
    return prepare_regression(in, budget);
}

// What the estimator strategies read and write.
EstimatorInputs Engine::estimator_inputs() noexcept
{
    // Under antithetic sampling the pair difference already cancels any
    // constant baseline.
    EstimatorInputs in{dist_, grad_, hess_, regr_, ring_, noise_,
                       opt_.antithetic ? NPGPE_BASELINE_NONE : opt_.gradient_baseline, opt_.hessian_baseline,
                       newton(), split_baselines(), reuse_radius(), est_,
                       floor_factor_};
    in.prior_hessian = &last_.hessian;
    return in;
}

// The end of a batch: estimate, then move (unit step) or start the search for
// the step length.
npgpe_status Engine::step_sampling(Error &err) noexcept
{
    EstimatorInputs in = estimator_inputs();
    Estimate est;
    if (estimator(newton() ? opt_.estimator : NPGPE_ESTIMATOR_SCORE).estimate(in, est) ==
        Estimator::Result::more_samples) {
        reset_phase(); // another batch from here
        return NPGPE_OK;
    }
    unsigned flags = est.flags;
    switch (opt_.method) {
    case NPGPE_PGPE: // mu += alpha grad
        scale_by_power_of_two(est_.grad, est.e_grad, delta_);
        delta_ *= opt_.step_size;
        break;
    case NPGPE_NATURAL: // mu += alpha F^-1 grad, F = Sigma^-1
        scale_by_power_of_two(est_.grad, est.e_grad, delta_);
        delta_ = opt_.step_size * delta_.cwiseProduct(dist_.sigma.cwiseAbs2());
        break;
    case NPGPE_NEWTON: // mu -= H'^-1 grad (the scale 2^e of each estimate cancels but for its ratio)
        switch (newton_step(est.e_grad, est.e_hess, est.regression, flags)) {
        case NewtonDirection::Outcome::ok:
            break;
        case NewtonDirection::Outcome::zero_hessian:
            return err.fail(NPGPE_ENUMERIC, "the Hessian estimate is zero (are all returns "
                            "identical?); the batch is kept: npgpe_discard_batch drops it");
        case NewtonDirection::Outcome::not_finite:
            return err.fail(NPGPE_ENUMERIC, "the Newton direction is not finite; the batch is "
                            "kept: npgpe_discard_batch drops it");
        }
        break;
    }
    const bool stays = (flags & NPGPE_FLAG_NO_INFORMATION) != 0;
    const bool search = newton() && control().searches() && !stays;
    if (!search) {
        if (npgpe_status s = move_mean(delta_, flags, est_.hess, est_.hess_se, err))
            return s;
    } else if (!delta_.allFinite()) {
        return err.fail(NPGPE_ENUMERIC, "the Newton direction is not finite; the batch is kept: "
                        "npgpe_discard_batch drops it");
    }

    scale_by_power_of_two(est_.grad, est.e_grad, last_.gradient);
    scale_by_power_of_two(est_.grad_se, est.e_grad, last_.gradient_se);
    last_.b_grad = est.b_grad;
    if (newton()) {
        scale_by_power_of_two(est_.hess, est.e_hess, last_.hessian);
        scale_by_power_of_two(est_.hess_se, est.e_hess, last_.hessian_se);
        last_.b_hess = est.b_hess;
    }
    last_.flags = flags;
    if (!search) {
        // Under the noise safeguard a batch without information moves nothing
        // (t = 0); the paper's rule moves by its step, zero or not.
        last_.t = stays && opt_.safeguard == NPGPE_SAFEGUARD_NOISE ? 0.0 : 1.0;
        ++iteration_;
        discard_batch();
        return NPGPE_OK;
    }
    // The search: evaluate candidate means along the direction.
    search_.direction = delta_;
    // g^T direction from the gradient's mantissas: the gradient itself can
    // exceed the double range (returns near it over a tiny sigma) while the
    // slope, an increase of the return, does not; saturated if it does too.
    search_.slope = saturated(std::ldexp(est_.grad.dot(search_.direction), est.e_grad));
    choose_evaluations(control().predict(search_, search_.slope, search_.direction.cwiseQuotient(dist_.sigma).norm()));
    control().begin(search_, search_.slope, search_.evaluations > 1);
    reset_phase();
    phase_ = candidates;
    return NPGPE_OK;
}

// The Newton direction of the estimates in est_.grad (units 2^e_grad) and
// est_.hess (2^e_hess), with their standard errors, into delta_ in theta
// units, by the safeguard chosen. A batch that carries no information (a
// flat batch, or a gradient within its noise under NPGPE_SAFEGUARD_NOISE)
// gives a zero step and NPGPE_FLAG_NO_INFORMATION.
NewtonDirection::Outcome Engine::newton_step(int e_grad, int e_hess, bool regression, unsigned &flags) noexcept
{
    const bool noise = opt_.safeguard == NPGPE_SAFEGUARD_NOISE;
    const bool flat = est_.grad.isZero(0.0) && est_.hess.isZero(0.0);
    const bool grad_se_known = est_.grad_se.allFinite(), hess_se_known = est_.hess_se.allFinite();
    if (flat || (noise && grad_se_known && !NoiseSafeguard::informative(est_.grad, est_.grad_se))) {
        delta_.setZero();
        flags |= NPGPE_FLAG_NO_INFORMATION;
        return NewtonDirection::Outcome::ok;
    }
    NewtonDirection::Floor floor;
    floor.delta_rel = opt_.eigen_floor;
    if (noise && hess_se_known) {
        floor.stderr = &est_.hess_se;
        // A fit's errors have n - p degrees of freedom, a score estimate's n - 1.
        floor.multiple = noise_multiple_(regression ? regr_.residual_dof() + 1 : hess_.count(), dim());
    }
    bool modified = false, noise_limited = false;
    const auto outcome = newton_.compute(est_.hess, est_.grad, floor, delta_, modified, noise_limited);
    if (outcome == NewtonDirection::Outcome::zero_hessian && noise) {
        // No curvature and none within the noise: nothing scales a step.
        delta_.setZero();
        flags |= NPGPE_FLAG_NO_INFORMATION;
        return NewtonDirection::Outcome::ok;
    }
    if (outcome != NewtonDirection::Outcome::ok)
        return outcome;
    scale_by_power_of_two(delta_, e_grad - e_hess, delta_);
    if (modified)
        flags |= NPGPE_FLAG_HESSIAN_MODIFIED;
    if (noise) {
        const double f = NoiseSafeguard::fraction(delta_, dist_.sigma);
        if (f < 1.0) {
            delta_ *= f;
            noise_limited = true;
        }
    }
    if (noise_limited)
        flags |= NPGPE_FLAG_NOISE_LIMITED;
    return NewtonDirection::Outcome::ok;
}

// Adaptive sampling (after ASTRO-DF): m returns per candidate, so that the
// difference of two candidate means, sd s sqrt(2/m), is at most kappa times
// the increase the model predicts. While only fits' residuals have measured
// the noise, they may be model misfit: two returns per candidate tell.
void Engine::choose_evaluations(double predicted) noexcept
{
    search_.evaluations = 0;
    if (!opt_.adaptive_sampling || !noise_.known())
        return;
    if (!noise_.replicated() && noise_.sd() > 0.0) {
        search_.evaluations = std::max<std::size_t>(opt_.candidate_evaluations, 2);
        return;
    }
    constexpr double kappa = 0.5;
    constexpr std::size_t most = max_adaptive_evaluations;
    const double ratio = noise_.sd() / (kappa * predicted);
    const double want = predicted > 0.0 ? std::ceil(2.0 * ratio * ratio) : static_cast<double>(most);
    const std::size_t m = want >= static_cast<double>(most) ? most : want >= 1.0 ? static_cast<std::size_t>(want) : 1;
    search_.evaluations = std::max(opt_.candidate_evaluations, m);
}

// The end of a step-length phase: the search goes on, or the iteration ends.
npgpe_status Engine::step_candidates(Error &err) noexcept
{
    const std::size_t evaluated = phase_size() / evaluations();
    for (std::size_t k = 0; k < evaluated; ++k)
        noise_.observe_replicates(search_.candidate_m2[k], evaluations());
    const SearchOutcome next = control().observe(search_, search_.candidate_mean, returns_exact(), exact_shortenings());
    if (!next.done) {
        control().commit(search_, next);
        reset_phase();
        return NPGPE_OK;
    }
    delta_ = next.t * search_.direction;
    if (npgpe_status s = move_mean(delta_, last_.flags, last_.hessian, last_.hessian_se, err))
        return s;
    control().commit(search_, next);
    finish_search(next.t);
    move_to_best();
    return NPGPE_OK;
}

// After the stall restart, where it acts (restarts()), a sample told a
// better return than the mean's: the mean moves there
// (core/stall_restart.hpp). The best theta is the host's, inside the
// bounds; its unmapped point maps back to it.
void Engine::move_to_best() noexcept
{
    if (!restarts() || !restart_.moves_to_best(stop_.best_return(), search_.f0_known, search_.f0))
        return;
    dist_.mu = stop_.best_theta();
    if (box_.active())
        box_.unmap(dist_.mu.data());
    search_.f0 = stop_.best_return();
    last_.flags |= NPGPE_FLAG_MOVED_TO_BEST;
}

void Engine::finish_search(double t) noexcept
{
    last_.t = t;
    if (t == 0.0)
        last_.flags |= NPGPE_FLAG_STEP_REJECTED;
    else if (t < 1.0)
        last_.flags |= NPGPE_FLAG_STEP_SHORTENED;
    else if (t > 1.0)
        last_.flags |= NPGPE_FLAG_STEP_EXTENDED;
    ++iteration_;
    phase_ = sampling;
    reset_phase();
}

} // namespace libnpgpe
