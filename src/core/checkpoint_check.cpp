#include "core/checkpoint.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

namespace {

template <class Dense>
bool has_nan(const Dense &a) noexcept
{
    for (Eigen::Index i = 0; i < a.size(); ++i)
        if (std::isnan(a.data()[i]))
            return true;
    return false;
}

} // namespace

// Refuses a well-formed blob whose fields no sequence of calls could have
// produced. Each component checks its own invariants (its check()); here
// they are sequenced, with what ties one component to another and to the
// engine's counters.
npgpe_status Checkpoint::check_state(const Engine &e, Error &err)
{
    const Options &o = e.opt_;
    const bool newton = o.method == NPGPE_NEWTON;
    const bool searching = e.phase_ == Engine::candidates;
    const bool regression = o.estimator == NPGPE_ESTIMATOR_REGRESSION;
    const std::size_t cap = e.pending_.capacity();
    const auto bad = [&err](const char *what) {
        return err.fail(NPGPE_ECORRUPT, "checkpoint is inconsistent: %s", what);
    };
    Error scratch;
    const char *what = check_options(e, scratch);
    if (what)
        return bad(what);

    // Counters. Samples of the current phase have sequence numbers
    // first_seq, first_seq + 1, ... in the order they were asked.
    const std::size_t phase_size = e.phase_size();
    if (e.asked_ > phase_size || e.told_ > e.asked_)
        return bad("more samples asked than the phase holds, or told than asked");
    if (e.seq_ < 1 || e.seq_ - 1 < e.asked_ || e.seq_ > (std::uint64_t(1) << (64 - PendingSamples::slot_bits)))
        return bad("sequence number out of range");
    if (e.open_pair_ != PendingSamples::none && static_cast<std::size_t>(e.open_pair_) >= cap)
        return bad("open pair slot beyond the table");
    const std::uint64_t first_seq = e.seq_ - e.asked_;

    const bool pairs = o.antithetic && !searching; // candidates are never mirrored
    const PendingSamples &p = e.pending_;
    if ((what = e.rng_.check()) || (what = e.noise_.check()) || (what = e.ring_.check()) ||
        (what = p.check(first_seq, e.seq_, pairs)))
        return bad(what);

    // Pending table against the counters. Antithetic pairs (2k, 2k+1) both
    // stay pending until both are told.
    std::size_t told_waiting = 0, pending_pairs = 0, pending_pairs_below_half = 0, pending_below_half = 0;
    const std::size_t units = o.antithetic ? e.batch_ / 2 : e.batch_, half = units / 2;
    for (std::size_t u = 0; u < cap; ++u) {
        const std::int32_t s = static_cast<std::int32_t>(u);
        if (p.id(s) == 0)
            continue;
        told_waiting += p.told(s);
        const std::size_t i = p.index(s);
        if (!pairs) {
            pending_below_half += i < half;
            continue;
        }
        const std::int32_t mate = p.partner(s);
        const bool plus = i % 2 == 0;
        if (plus && i + 1 == e.asked_) { // the open pair: its mirror is not asked yet
            if (mate != PendingSamples::none || e.open_pair_ != s)
                return bad("the open antithetic sample is linked or not recorded as open");
            continue;
        }
        if (mate == PendingSamples::none || static_cast<std::size_t>(mate) >= cap || p.id(mate) == 0 ||
            p.partner(mate) != s || p.index(mate) != (plus ? i + 1 : i - 1))
            return bad("an antithetic sample's partner is missing or is not its mirror");
        if (plus) {
            if (p.told(s) && p.told(mate))
                return bad("a fully told antithetic pair is still pending");
            if (!(p.z(mate) == -p.z(s)))
                return bad("an antithetic pair is not mirrored");
            ++pending_pairs;
            pending_pairs_below_half += i / 2 < half;
        }
    }
    if (e.told_ != e.asked_ - p.in_use() + told_waiting)
        return bad("told count does not match the pending table");
    if (pairs && e.asked_ % 2 == 1) {
        const std::int32_t s = e.open_pair_;
        if (s == PendingSamples::none || p.id(s) == 0 || p.index(s) != e.asked_ - 1)
            return bad("the open antithetic sample is missing");
    }

    // Estimators hold exactly the told units routed to each; a step-length
    // phase holds none. Split baselines: each holds the other half's sums.
    std::size_t told_units = 0, told_below_half = 0, regression_n = 0;
    if (!searching && !o.antithetic) {
        told_units = e.asked_ - p.in_use();
        told_below_half = std::min(e.asked_, half) - pending_below_half;
        regression_n = told_units;
    } else if (!searching) {
        told_units = e.asked_ / 2 - pending_pairs;
        told_below_half = std::min(e.asked_ / 2, half) - pending_pairs_below_half;
        regression_n = 2 * told_units;
    }
    const std::size_t want_grad = (newton && o.double_sampling) ? told_below_half : told_units;
    const std::size_t want_hess = !newton ? 0 : o.double_sampling ? told_units - told_below_half : told_units;
    const bool split = newton && o.double_sampling && o.baseline_split;
    // Under reuse the fit is built from the ring at the step (and stays
    // there if the step fails and keeps its batch).
    const std::size_t regression_lo = !regression ? 0 : e.reuse() ? 0 : regression_n;
    const std::size_t regression_hi = !regression ? 0 : e.reuse() ? e.ring_.size() : regression_n;
    if ((what = e.grad_.check(want_grad, split ? want_hess : 0)) ||
        (what = e.hess_.check(want_hess, split ? want_grad : 0)) ||
        (what = e.regr_.check(regression_lo, regression_hi)))
        return bad(what);

    if ((what = check_step_control(e)) || (what = e.stop_.check()))
        return bad(what);
    const StopCriteria &st = e.stop_;
    if (st.has_best() && !e.box_.contains(st.best_theta().data()))
        return bad("best so far inconsistent");
    return NPGPE_OK;
}

// The options and the distribution by the rules of create and the setters:
// nullptr, or a reason (which may be the text of `scratch`).
const char *Checkpoint::check_options(const Engine &e, Error &scratch)
{
    const Options &o = e.opt_;
    const std::size_t dim = e.dim(), cap = e.pending_.capacity();
    if (Engine::validate(o.method, dim, e.dist_.mu.data(), e.dist_.sigma.data(), e.batch_, scratch) ||
        Engine::validate(o.method, dim, e.dist_.mu.data(), e.sigma0_.data(), e.batch_, scratch) ||
        e.check_sampling_layout(o.double_sampling, o.antithetic, cap, scratch) || !o.consistent(e.batch_, scratch))
        return scratch.text();
    if (e.search_.evaluations > (std::size_t(1) << 20) || (!o.adaptive_sampling && e.search_.evaluations != 0))
        return "adaptive candidate evaluations out of range";
    if (e.ring_.capacity() != o.sample_reuse ||
        (o.sample_reuse && o.sample_reuse < std::max(e.batch_, RegressionEstimator::coefficients(dim))))
        return "sample ring smaller than a batch or the fit";
    if (o.estimator == NPGPE_ESTIMATOR_REGRESSION && !e.reuse() && e.batch_ < RegressionEstimator::coefficients(dim))
        return "a regression batch smaller than the fit without sample reuse";
    if (!(e.floor_factor_.array() >= 0.0).all())
        return "noise estimate out of range";
    if (e.phase_ == Engine::candidates && o.step_control == NPGPE_STEP_UNIT)
        return "a step-length phase without step-length control";
    return nullptr;
}

// Step-length control and what the last step used: nullptr, or a reason.
const char *Checkpoint::check_step_control(const Engine &e) noexcept
{
    const bool newton = e.opt_.method == NPGPE_NEWTON, searching = e.phase_ == Engine::candidates;
    if (const char *what = e.search_.check(searching, e.opt_.step_control, e.dist_.sigma))
        return what;
    if (!(e.last_t_ >= 0.0 && e.last_t_ <= LineSearch::max_t))
        return "last step length out of range";

    // What the last step used: zero before the first; overflow to +-inf is
    // possible in a reported estimate, NaN is not.
    if ((e.last_gradient_se_.array() < 0.0).any() || has_nan(e.last_gradient_se_) ||
        (e.last_hessian_se_.array() < 0.0).any() || has_nan(e.last_hessian_se_))
        return "last step's standard errors negative or NaN";
    if (has_nan(e.last_gradient_) || has_nan(e.last_hessian_) || std::isnan(e.last_b_grad_) ||
        std::isnan(e.last_b_hess_))
        return "last step's estimates are NaN";
    if (!newton && (e.last_b_hess_ != 0.0 || e.last_flags_ != 0))
        return "a Hessian baseline or step flags on a method without a Hessian";
    // Under step control an estimate precedes its iteration's end, and a
    // search abandoned by npgpe_discard_batch leaves it behind at iteration 0.
    if (e.iteration_ == 0 && !searching && e.opt_.step_control == NPGPE_STEP_UNIT &&
        (!e.last_gradient_.isZero(0.0) || !e.last_hessian_.isZero(0.0) || !e.last_gradient_se_.isZero(0.0) ||
         !e.last_hessian_se_.isZero(0.0) || e.last_b_grad_ != 0.0 || e.last_b_hess_ != 0.0 ||
         e.last_flags_ != 0 || e.last_t_ != 0.0))
        return "last step's estimates before any step";
    return nullptr;
}

} // namespace libnpgpe
