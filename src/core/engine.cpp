#include "core/engine.hpp"

#include "core/sigma_adaptation.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <limits>

namespace libnpgpe {

npgpe_status Engine::validate(npgpe_method method, std::size_t dim, const double *mean0,
                              const double *sigma, std::size_t batch_size, Error &err) noexcept
{
    if (method != NPGPE_PGPE && method != NPGPE_NATURAL && method != NPGPE_NEWTON)
        return err.fail(NPGPE_EINVAL, "unknown method %d", static_cast<int>(method));
    if (dim == 0)
        return err.fail(NPGPE_EINVAL, "dim must be at least 1");
    if (method == NPGPE_NEWTON && dim > max_newton_dim)
        return err.fail(NPGPE_EINVAL, "dim %zu exceeds %zu, the largest Newton PGPE supports "
                        "(its Hessian has dim^2 entries)", dim, max_newton_dim);
    if (dim > static_cast<std::size_t>(PTRDIFF_MAX / sizeof(double)))
        return err.fail(NPGPE_EINVAL, "dim %zu is too large", dim);
    if (batch_size < 2)
        return err.fail(NPGPE_EINVAL, "batch_size must be at least 2, got %zu", batch_size);
    for (std::size_t i = 0; i < dim; ++i) {
        if (!std::isfinite(mean0[i]) || std::fabs(mean0[i]) > max_abs_mean)
            return err.fail(NPGPE_EINVAL, "mean0[%zu] = %g is not finite or exceeds %g in magnitude",
                            i, mean0[i], max_abs_mean);
        if (!(sigma[i] >= min_sigma && sigma[i] <= max_sigma))
            return err.fail(NPGPE_EINVAL, "sigma[%zu] = %g is outside [%g, %g]", i, sigma[i],
                            min_sigma, max_sigma);
    }
    return NPGPE_OK;
}

Engine::Engine(npgpe_method method, std::size_t dim, const double *mean0, const double *sigma,
               std::size_t batch_size, uint64_t seed)
    : opt_(method, batch_size), dist_(mean0, sigma, static_cast<Eigen::Index>(dim)), rng_(seed),
      pending_(static_cast<Eigen::Index>(dim), static_cast<std::size_t>(option_default(NPGPE_OPTION_MAX_PENDING, method, batch_size))),
      grad_(static_cast<Eigen::Index>(dim)),
      hess_(method == NPGPE_NEWTON ? Eigen::Index(dim) : 0, method == NPGPE_NEWTON ? Eigen::Index(dim) : 0),
      regr_(0), newton_(method == NPGPE_NEWTON ? Eigen::Index(dim) : 0),
      stop_(static_cast<Eigen::Index>(dim)), ring_(0, 0), average_(static_cast<Eigen::Index>(dim)), batch_(batch_size),
      search_(static_cast<Eigen::Index>(dim)), last_(static_cast<Eigen::Index>(dim))
{
    // Every method sizes the Hessian's arrays dim x dim (the constructor read
    // the method before setting it): the checkpoint format stores them so.
    const Eigen::Index d = static_cast<Eigen::Index>(dim), dh = d;
    g_.setZero(d);
    est_.allocate(d, dh);
    delta_.setZero(d);
    mu_next_.setZero(d);
    sigma0_ = dist_.sigma;
    theta_ws_.setZero(d);
    floor_factor_.setZero(d);
    floor_.setZero(d);
    narrowest_.setZero(d);
    G_.setZero(dh, dh);
}

// ---- bounds ----------------------------------------------------------------

npgpe_status Engine::set_bounds(const double *lower, const double *upper, Error &err)
{
    const long bad = BoxTransform::first_invalid(dim(), lower, upper);
    if (bad >= 0) {
        const std::size_t i = static_cast<std::size_t>(bad);
        return err.fail(NPGPE_EINVAL, "bounds of coordinate %zu are [%g, %g]: they need lower <= upper, "
                        "no NaN, lower < +inf and upper > -inf", i, lower ? lower[i] : -INFINITY,
                        upper ? upper[i] : INFINITY);
    }
    if (npgpe_status s = refuse_if_started("the bounds", err))
        return s;
    Eigen::VectorXd x(dist_.mu.size());
    host_mean(x.data());
    BoxTransform fresh;
    fresh.set(dim(), lower, upper); // may throw: nothing has changed yet
    for (Eigen::Index i = 0; i < x.size(); ++i)
        if (!(x[i] >= fresh.lower()[i] && x[i] <= fresh.upper()[i]))
            return err.fail(NPGPE_EINVAL, "the mean's coordinate %ld = %g lies outside its bounds [%g, %g]",
                            static_cast<long>(i), x[i], fresh.lower()[i], fresh.upper()[i]);
    if (stop_.has_best() && !fresh.contains(stop_.best_theta().data()))
        stop_.forget_best(); // a best outside the box is no longer a solution
    fresh.unmap(x.data());
    box_ = std::move(fresh);
    dist_.mu = x;
    search_.f0_known = false; // a line search evaluates the mean again
    return NPGPE_OK;
}

void Engine::host_mean(double *out) const noexcept
{
    std::copy(dist_.mu.data(), dist_.mu.data() + dist_.mu.size(), out);
    box_.map(out);
}

void Engine::average_mean(double *out) const noexcept
{
    host_mean(out);
    average_.choose(stop_.max_evaluations, stop_.evaluations(), dist_.sigma, out);
}

bool Engine::first_untold(uint64_t *id, double *theta) const noexcept
{
    const std::int32_t s = pending_.first_untold();
    if (s == PendingSamples::none)
        return false;
    *id = pending_.id(s);
    dist_.theta(pending_.z(s), 1.0, theta);
    box_.map(theta);
    return true;
}

// ---- ask / tell ------------------------------------------------------------

std::size_t Engine::phase_size() const noexcept
{
    if (phase_ == sampling)
        return sampling_size();
    return control().candidates(search_.line_search) * evaluations();
}

// The samples of a batch: batch_size; under adaptive sampling with sample
// reuse and a batch taken whole (no double sampling), once repeated
// candidate evaluations have shown the returns exact (their sd is 0), one
// sample (exact_batch_). The ring holds the rest of the fit, exact returns
// need no averaging, and a mirror would spend an evaluation on a point the
// fit needs no more than any other. (The noise estimate changes only in a
// step, so a batch under way keeps its size. Handles with double sampling,
// among them every recommended handle of the libraries before this rule,
// keep their batches.)
std::size_t Engine::sampling_size() const noexcept
{
    if (!(opt_.adaptive_sampling && reuse() && !opt_.double_sampling && returns_exact()))
        return batch_;
    return std::min(batch_, exact_batch_);
}

std::size_t Engine::asks_left() const noexcept
{
    const std::uint64_t allowed = stop_.asks_allowed(asked_ - told_);
    return static_cast<std::size_t>(std::min<std::uint64_t>(phase_size() - asked_, allowed));
}

npgpe_status Engine::check_can_sample(std::size_t k, Error &err) const noexcept
{
    if (k > phase_size() - asked_)
        return err.fail(NPGPE_ESTATE, "%zu of the %zu samples of this %s have been asked, so %zu more "
                        "cannot be; tell their returns and call npgpe_step", asked_, phase_size(),
                        phase_ == sampling ? "batch" : "step-length phase", k);
    if (k > pending_.capacity() - pending_.in_use())
        return err.fail(NPGPE_ESTATE, "%zu samples are pending and the maximum is %zu "
                        "(npgpe_set_max_pending); tell some returns first", pending_.in_use(),
                        pending_.capacity());
    if (k > PendingSamples::max_seq - seq_)
        return err.fail(NPGPE_ESTATE, "the handle has issued %" PRIu64 " of its %" PRIu64 " ids, so %zu "
                        "more cannot be; start a new handle", seq_ - 1, PendingSamples::max_seq - 1, k);
    if (k > stop_.asks_allowed(asked_ - told_))
        return err.fail(NPGPE_ESTATE, "the budget of %" PRIu64 " evaluations (npgpe_set_max_evaluations) "
                        "allows %" PRIu64 " more asks, not %zu", stop_.max_evaluations,
                        stop_.asks_allowed(asked_ - told_), k);
    return NPGPE_OK;
}

npgpe_status Engine::sample(double *theta, uint64_t *id, Error &err) noexcept
{
    return sample_batch(1, theta, id, err);
}

npgpe_status Engine::sample_batch(std::size_t k, double *thetas, uint64_t *ids, Error &err) noexcept
{
    if (k > 0 && !started()) // the first sample of a batch
        if (npgpe_status s = check_configuration(err))
            return s;
    if (npgpe_status s = check_can_sample(k, err))
        return s;
    for (std::size_t n = 0; n < k; ++n) {
        const std::int32_t s = pending_.acquire(seq_, asked_);
        auto z = pending_.z(s);
        if (phase_ == candidates) { // a candidate mean, exactly
            const double t = control().candidate_t(search_.line_search, search_.tried_fraction, asked_ / evaluations());
            z = t * search_.direction.cwiseQuotient(dist_.sigma);
        } else if (paired() && asked_ % 2 == 1) {
            // The mirror of the previous sample, which is still pending: a
            // pair completes only when both are told.
            z = -pending_.z(open_pair_);
            pending_.link(s, open_pair_);
        } else {
            for (Eigen::Index i = 0; i < z.size(); ++i)
                z[i] = rng_.standard_normal();
            open_pair_ = s;
        }
        dist_.theta(z, 1.0, thetas + n * dim());
        box_.map(thetas + n * dim());
        ids[n] = pending_.id(s);
        ++seq_;
        ++asked_;
    }
    return NPGPE_OK;
}

npgpe_status Engine::check_tell(uint64_t id, double ret, std::int32_t slot, Error &err) const noexcept
{
    if (slot == PendingSamples::none || pending_.claimed(slot))
        return err.fail(NPGPE_EUNKNOWN_ID, "id %" PRIu64 " is not pending: never issued, already "
                        "told, or from an earlier batch", id);
    if (!std::isfinite(ret))
        return err.fail(NPGPE_ENUMERIC, "return %g of sample %" PRIu64 " is not finite; the sample "
                        "stays pending", ret, id);
    return NPGPE_OK;
}

npgpe_status Engine::tell(uint64_t id, double ret, Error &err) noexcept
{
    const std::int32_t s = pending_.find_untold(id);
    if (npgpe_status st = check_tell(id, ret, s, err))
        return st;
    tell_slot(s, ret);
    return NPGPE_OK;
}

npgpe_status Engine::tell_batch(std::size_t k, const uint64_t *ids, const double *rets, Error &err) noexcept
{
    std::size_t n = 0;
    npgpe_status st = NPGPE_OK;
    for (; n < k; ++n) { // validate all, claiming slots to catch an id given twice
        const std::int32_t s = pending_.find_untold(ids[n]);
        if ((st = check_tell(ids[n], rets[n], s, err)) != NPGPE_OK)
            break;
        pending_.claim(s, true);
    }
    for (std::size_t m = 0; m < n; ++m)
        pending_.claim(pending_.find_untold(ids[m]), false);
    if (st != NPGPE_OK)
        return st;
    for (n = 0; n < k; ++n)
        tell_slot(pending_.find_untold(ids[n]), rets[n]);
    return NPGPE_OK;
}

void Engine::tell_slot(std::int32_t s, double ret) noexcept
{
    if (stop_.observe(ret)) { // a new best: its theta, as the host was given it
        dist_.theta(pending_.z(s), 1.0, stop_.best_theta().data());
        box_.map(stop_.best_theta().data());
    }
    const bool regression = opt_.estimator == NPGPE_ESTIMATOR_REGRESSION;
    if (phase_ != candidates)
        keep_in_ring(s, ret, 1);
    const bool stream = regression && !reuse(); // with reuse the fit is built from the ring
    if (phase_ == candidates) { // running mean of the candidate's returns
        const std::size_t k = pending_.index(s) / evaluations();
        search_.observe_candidate(k, ret);
        if (search_.candidate_told[k] == evaluations()) // once, with the mean of its returns
            keep_in_ring(s, search_.candidate_mean[k], evaluations());
        pending_.release(s);
    } else if (!paired()) {
        accumulate(pending_.index(s), pending_.z(s), ret, ret);
        if (stream)
            regr_.add(pending_.z(s), 1.0, ret);
        pending_.release(s);
    } else {
        const std::int32_t mate = pending_.partner(s);
        if (mate == PendingSamples::none || !pending_.told(mate)) {
            pending_.mark_told(s, ret); // waits for its mirror
        } else {
            const bool s_plus = pending_.index(s) % 2 == 0;
            const std::int32_t plus = s_plus ? s : mate;
            const double r_plus = s_plus ? ret : pending_.told_return(mate);
            const double r_minus = s_plus ? pending_.told_return(mate) : ret;
            // Halves first, so that two finite returns never overflow.
            accumulate(pending_.index(plus) / 2, pending_.z(plus), 0.5 * r_plus - 0.5 * r_minus,
                       0.5 * r_plus + 0.5 * r_minus);
            if (stream) {
                regr_.add(pending_.z(plus), 1.0, r_plus);
                regr_.add(pending_.z(plus), -1.0, r_minus);
            }
            pending_.release(s);
            pending_.release(mate);
        }
    }
    ++told_;
}

// Under sample reuse, the point of slot s enters the ring with the mean `ret`
// of its `evaluations` returns.
void Engine::keep_in_ring(std::int32_t s, double ret, std::size_t evaluations) noexcept
{
    if (!reuse())
        return;
    dist_.theta(pending_.z(s), 1.0, theta_ws_.data());
    ring_.push(theta_ws_, ret, evaluations);
}

// A unit is a sample, or an antithetic pair whose gradient return is the pair
// difference and whose Hessian return is the pair mean (G is even in z).
void Engine::accumulate(std::size_t unit, const Eigen::Ref<const Eigen::VectorXd> &z, double r_grad,
                        double r_hess) noexcept
{
    const bool to_gradient = !newton() || !opt_.double_sampling || unit < units() / 2;
    const bool to_hessian = newton() && (!opt_.double_sampling || unit >= units() / 2);
    if (to_gradient) {
        dist_.grad_log_density(z, g_);
        grad_.add(g_, r_grad);
    }
    if (to_hessian) {
        dist_.hessian_log_term(z, G_);
        hess_.add(G_, r_hess);
    }
    // Split baselines: each half's samples give the other half its baseline,
    // independent of the samples it corrects.
    if (split_baselines()) {
        if (to_gradient)
            hess_.add_to_baseline(dist_.hessian_log_term_norm2(z), r_hess);
        else
            grad_.add_to_baseline(dist_.grad_log_density_norm2(z), r_grad);
    }
}

// mu += move, then sigma adaptation, bounded by the curvature estimate behind
// the move and its standard errors (same units; empty for PGPE) and shaped
// by it (options.sigma_shape), or widened after a batch without information
// (widens_uninformed), or restarted at sigma0 where a local search of exact
// returns has stalled and widened or halved where a stage of the restarted
// search ends (core/stall_restart.hpp); nothing changes if the new
// mean would leave the representable range.
npgpe_status Engine::move_mean(const Eigen::VectorXd &move, unsigned flags, const Eigen::MatrixXd &hess,
                               const Eigen::MatrixXd &hess_se, Error &err) noexcept
{
    mu_next_ = dist_.mu + move;
    if (!mu_next_.allFinite() || mu_next_.cwiseAbs().maxCoeff() > max_abs_mean)
        return err.fail(NPGPE_ENUMERIC, "the step would move the mean beyond %g; the batch is kept: "
                        "npgpe_discard_batch drops it", max_abs_mean);
    dist_.mu.swap(mu_next_);
    if (opt_.sigma_adaptation && (flags & NPGPE_FLAG_NO_INFORMATION) && widens_uninformed()) {
        SigmaAdaptation::widen(sigma0_, max_sigma, dist_.sigma);
        return NPGPE_OK;
    }
    // A rejected search of exact returns under sample reuse with sigma at
    // its lower bound and no new best for a while: the local search has
    // stalled, and sigma restarts at sigma0; after the restart, a stage of
    // the search without a new best for a while ends, and sigma widens or
    // halves (core/stall_restart.hpp).
    const bool rejected = move.isZero(0.0);
    restart_.completed();
    if (rejected && restarts()) {
        if (restart_.due(dist_.sigma, sigma0_, min_sigma, stop_.stale())) {
            restart_.restart(stop_.best_return(), sigma0_, dist_.sigma);
            return NPGPE_OK;
        }
        if (restart_.stage_ends(stop_.stale(), stop_.best_return(), sigma0_, min_sigma, max_sigma, dist_.sigma))
            return NPGPE_OK;
    }
    // A step the noise limited is short for want of signal, not for being
    // near the optimum: narrowing sigma then would only make the next
    // estimates noisier. (A batch whose gradient is within its noise, near
    // the optimum, does narrow it.)
    if (opt_.sigma_adaptation && !(flags & NPGPE_FLAG_NOISE_LIMITED)) {
        SigmaAdaptation::noise_floor(noise_.sd(), opt_.antithetic, floor_factor_, sigma0_, floor_);
        const bool has_hessian = hess.rows() == dist_.mu.size();
        if (has_hessian)
            SigmaAdaptation::shrink_limit(hess, hess_se, narrowest_);
        const bool shaped = opt_.sigma_shape && has_hessian;
        // After a restart, rejected searches leave sigma as it is.
        if (!(rejected && restart_.restarted))
            SigmaAdaptation::update(move, sigma0_, floor_, narrowest_, min_sigma, max_sigma,
                                    shaped || restart_.restarted ? SigmaAdaptation::shape_hi : SigmaAdaptation::hi,
                                    dist_.sigma);
        if (shaped)
            SigmaAdaptation::shape(hess, hess_se, sigma0_, floor_, min_sigma, max_sigma, dist_.sigma);
    }
    return NPGPE_OK;
}

void Engine::reset_phase() noexcept
{
    pending_.release_all();
    grad_.reset();
    hess_.reset();
    regr_.reset();
    asked_ = told_ = 0;
    open_pair_ = PendingSamples::none;
    search_.clear_candidates();
}

void Engine::discard_batch() noexcept
{
    phase_ = sampling; // abandons a step-length search
    reset_phase();
}

} // namespace libnpgpe
