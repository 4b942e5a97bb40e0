#include "core/checkpoint.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

// Refuses a well-formed blob whose fields no sequence of calls could have
// produced. Each component checks its own invariants (its check()); here
// they are sequenced, with what ties one component to another and to the
// engine's counters.
const char *Engine::inconsistency(Error &scratch) const
{
    const Options &o = opt_;
    const bool newton = o.method == NPGPE_NEWTON;
    const bool searching = phase_ == candidates;
    const bool regression = o.estimator == NPGPE_ESTIMATOR_REGRESSION;
    const std::size_t cap = pending_.capacity();
    const char *what = check_options(scratch);
    if (what)
        return what;

    if (exact_batch_ < 1 || exact_batch_ > 2)
        return "a batch of exact returns is neither one sample nor a pair";
    if (exact_shortenings_ > 1)
        return "a line search's limit on shortened steps for exact returns is neither none nor one";
    // Counters. Samples of the current phase have sequence numbers
    // first_seq, first_seq + 1, ... in the order they were asked.
    if (asked_ > phase_size() || told_ > asked_)
        return "more samples asked than the phase holds, or told than asked";
    if (seq_ < 1 || seq_ - 1 < asked_ || seq_ > PendingSamples::max_seq)
        return "sequence number out of range";
    if (open_pair_ != PendingSamples::none && static_cast<std::size_t>(open_pair_) >= cap)
        return "open pair slot beyond the table";
    const std::uint64_t first_seq = seq_ - asked_;

    const bool pairs = paired() && !searching; // candidates are never mirrored
    const PendingSamples &p = pending_;
    if ((what = rng_.check()) || (what = noise_.check()) || (what = average_.check()) || (what = ring_.check()) ||
        (what = p.check(first_seq, seq_, pairs)))
        return what;
    if (average_.count() > iteration_ || average_.window_count() > iteration_)
        return "more means averaged than iterations completed";

    // Pending table against the counters. Antithetic pairs (2k, 2k+1) both
    // stay pending until both are told.
    std::size_t told_waiting = 0, pending_pairs = 0, pending_pairs_below_half = 0, pending_below_half = 0;
    const std::size_t half = units() / 2;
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
        if (plus && i + 1 == asked_) { // the open pair: its mirror is not asked yet
            if (mate != PendingSamples::none || open_pair_ != s)
                return "the open antithetic sample is linked or not recorded as open";
            continue;
        }
        if (mate == PendingSamples::none || static_cast<std::size_t>(mate) >= cap || p.id(mate) == 0 ||
            p.partner(mate) != s || p.index(mate) != (plus ? i + 1 : i - 1))
            return "an antithetic sample's partner is missing or is not its mirror";
        if (plus) {
            if (p.told(s) && p.told(mate))
                return "a fully told antithetic pair is still pending";
            if (!(p.z(mate) == -p.z(s)))
                return "an antithetic pair is not mirrored";
            ++pending_pairs;
            pending_pairs_below_half += i / 2 < half;
        }
    }
    if (told_ != asked_ - p.in_use() + told_waiting)
        return "told count does not match the pending table";
    if (pairs && asked_ % 2 == 1) {
        const std::int32_t s = open_pair_;
        if (s == PendingSamples::none || p.id(s) == 0 || p.index(s) != asked_ - 1)
            return "the open antithetic sample is missing";
    }

    // Estimators hold exactly the told units routed to each; a step-length
    // phase holds none. Split baselines: each holds the other half's sums.
    std::size_t told_units = 0, told_below_half = 0, regression_n = 0;
    if (!searching && !pairs) {
        told_units = asked_ - p.in_use();
        told_below_half = std::min(asked_, half) - pending_below_half;
        regression_n = told_units;
    } else if (!searching) {
        told_units = asked_ / 2 - pending_pairs;
        told_below_half = std::min(asked_ / 2, half) - pending_pairs_below_half;
        regression_n = 2 * told_units;
    }
    const std::size_t want_grad = (newton && o.double_sampling) ? told_below_half : told_units;
    const std::size_t want_hess = !newton ? 0 : o.double_sampling ? told_units - told_below_half : told_units;
    const bool split = newton && o.double_sampling && o.baseline_split;
    // Under reuse the fit is built from the ring at the step (and stays
    // there if the step fails and keeps its batch).
    const std::size_t regression_lo = !regression ? 0 : reuse() ? 0 : regression_n;
    const std::size_t regression_hi = !regression ? 0 : reuse() ? ring_.size() : regression_n;
    if ((what = grad_.check(want_grad, split ? want_hess : 0)) ||
        (what = hess_.check(want_hess, split ? want_grad : 0)) ||
        (what = regr_.check(regression_lo, regression_hi)))
        return what;

    // (The last step's estimates may exist at iteration 0: under step control
    // an estimate precedes its iteration's end, a search abandoned by
    // npgpe_discard_batch leaves it behind, and the step control may change
    // after that.)
    if ((what = search_.check(searching, o.step_control, dist_.sigma)) || (what = last_.check(newton)) ||
        (what = stop_.check()) || (what = restart_.check()))
        return what;
    // A candidate's running mean and sum of squared deviations start at 0,
    // and its first return leaves the sum at 0 (from a mean far from the
    // returns that follow, rounding could drive the sum negative).
    for (std::size_t k = 0; k < 2; ++k) {
        const std::size_t n = told_to_candidate(k);
        if ((n == 0 && search_.candidate_mean[k] != 0.0) || (n <= 1 && search_.candidate_m2[k] != 0.0))
            return "a candidate's returns do not match the returns told to it";
    }
    const StopCriteria &st = stop_;
    if (st.has_best() && !box_.contains(st.best_theta().data()))
        return "best so far inconsistent";
    return nullptr;
}

// The options and the distribution by the rules of create and the setters:
// nullptr, or a reason (which may be the text of `scratch`).
const char *Engine::check_options(Error &scratch) const
{
    const Options &o = opt_;
    const std::size_t d = dim();
    if (validate(o.method, d, dist_.mu.data(), dist_.sigma.data(), batch_, scratch) ||
        validate(o.method, d, dist_.mu.data(), sigma0_.data(), batch_, scratch) ||
        check_configuration(scratch) || !o.consistent(batch_, scratch))
        return scratch.text();
    // The count adaptive sampling chose for the last search stays after it,
    // also when the option is then switched off; the next search sets it.
    if (search_.evaluations > (std::size_t(1) << 20))
        return "adaptive candidate evaluations out of range";
    if (ring_.capacity() != o.sample_reuse ||
        (o.sample_reuse && o.sample_reuse < std::max(batch_, RegressionEstimator::coefficients(d))))
        return "sample ring smaller than a batch or the fit";
    if (!(floor_factor_.array() >= 0.0).all())
        return "noise estimate out of range";
    if (phase_ == candidates && o.step_control == NPGPE_STEP_UNIT)
        return "a step-length phase without step-length control";
    return nullptr;
}

} // namespace libnpgpe
