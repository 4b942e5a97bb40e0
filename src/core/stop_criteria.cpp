#include "core/stop_criteria.hpp"

#include <cmath>

namespace libnpgpe {

StopCriteria::StopCriteria(Eigen::Index dim)
    : best_theta_(Eigen::VectorXd::Zero(dim)), mu_before_(Eigen::VectorXd::Zero(dim)),
      sigma_before_(Eigen::VectorXd::Ones(dim))
{
}

npgpe_status StopCriteria::set_target(double t, Error &err) noexcept
{
    if (std::isnan(t) || t == -INFINITY)
        return err.fail(NPGPE_EINVAL, "target return must be a number above -inf (+inf switches it "
                        "off), got %g", t);
    target = t;
    return NPGPE_OK;
}

npgpe_status StopCriteria::set_xtol(double tol, Error &err) noexcept
{
    if (!(std::isfinite(tol) && tol >= 0.0))
        return err.fail(NPGPE_EINVAL, "xtol must be finite and >= 0 (0 switches it off), got %g", tol);
    xtol = tol;
    return NPGPE_OK;
}

std::uint64_t StopCriteria::asks_allowed(std::uint64_t outstanding) const noexcept
{
    if (max_evaluations == 0)
        return UINT64_MAX;
    const std::uint64_t spent = evaluations_ + outstanding;
    return spent >= max_evaluations ? 0 : max_evaluations - spent;
}

bool StopCriteria::observe(double ret) noexcept
{
    ++evaluations_;
    if (has_best_ && !(ret > best_))
        return false;
    has_best_ = true;
    best_ = ret;
    improved_ = true;
    return true;
}

void StopCriteria::begin_step(const Eigen::VectorXd &mu, const Eigen::VectorXd &sigma) noexcept
{
    mu_before_ = mu;
    sigma_before_ = sigma;
}

void StopCriteria::end_iteration(const Eigen::VectorXd &mu, bool rejected) noexcept
{
    if (!rejected) {
        double longest = 0.0;
        for (Eigen::Index i = 0; i < mu.size(); ++i)
            longest = std::fmax(longest, std::fabs(mu[i] - mu_before_[i]) / sigma_before_[i]);
        last_step_ = longest;
    }
    stale_ = improved_ ? 0 : stale_ + 1;
    improved_ = false;
}

// In this order when several hold: the target, the budget, the step length,
// the stagnation.
npgpe_stop_reason StopCriteria::reason(bool step_due) const noexcept
{
    if (has_best_ && best_ >= target)
        return NPGPE_STOP_TARGET;
    if (max_evaluations > 0 && evaluations_ >= max_evaluations && !step_due)
        return NPGPE_STOP_MAX_EVALUATIONS;
    if (xtol > 0.0 && last_step_ < xtol)
        return NPGPE_STOP_XTOL;
    if (patience > 0 && stale_ >= patience)
        return NPGPE_STOP_NO_PROGRESS;
    return NPGPE_STOP_NONE;
}

const char *StopCriteria::check() const noexcept
{
    if (std::isnan(target) || target == -INFINITY || !(std::isfinite(xtol) && xtol >= 0.0))
        return "stop settings out of their domain";
    if (std::isnan(last_step_) || last_step_ < 0.0 || !best_theta_.allFinite() ||
        (has_best_ ? !std::isfinite(best_) || evaluations_ == 0
                   : (best_ != -INFINITY || improved_ || !best_theta_.isZero(0.0))))
        return "best so far inconsistent";
    return nullptr;
}

} // namespace libnpgpe
