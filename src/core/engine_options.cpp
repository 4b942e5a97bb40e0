// The engine's options: the checks every row of core/options.def implies,
// then the behaviour of the options that need more than a stored value.
#include "core/engine.hpp"

#include <algorithm>

namespace libnpgpe {

static_assert(PendingSamples::max_capacity == (std::size_t(1) << 24), "max_pending's range in core/options.def");
static_assert(SampleRing::max_capacity == (std::size_t(1) << 20), "sample_reuse's range in core/options.def");

namespace {

const char *methods_text(unsigned methods) noexcept
{
    switch (methods) {
    case NEWTON_ONLY: return "Newton PGPE";
    case NOT_NEWTON: return "PGPE and natural PGPE";
    }
    return "every method";
}

const char *method_name(npgpe_method m) noexcept
{
    switch (m) {
    case NPGPE_PGPE: return "PGPE";
    case NPGPE_NATURAL: return "natural PGPE";
    case NPGPE_NEWTON: return "Newton PGPE";
    }
    return "?";
}

} // namespace

npgpe_status Engine::set_option(long o, double value, Error &err)
{
    const OptionRow *row = option_row(o);
    if (!row)
        return err.fail(NPGPE_EINVAL, "unknown option %ld", o);
    if (!row->applies(opt_.method))
        return err.fail(NPGPE_ESTATE, "%s applies to %s only, not to %s", row->noun,
                        methods_text(row->methods), method_name(opt_.method));
    if (!row->admits(value))
        return err.fail(NPGPE_EINVAL, "%s must be %s in [%g, %g], got %g", row->noun,
                        row->kind == OptionKind::REAL ? "a number" : "an integer", row->lower, row->upper,
                        value);
    if (!row->while_sampling)
        if (npgpe_status s = refuse_if_started(row->noun, err))
            return s;
    return apply_option(row->id, value, err);
}

npgpe_status Engine::get_option(long o, double &value, Error &err) const noexcept
{
    const OptionRow *row = option_row(o);
    if (!row)
        return err.fail(NPGPE_EINVAL, "unknown option %ld", o);
    value = row->id == NPGPE_OPTION_MAX_PENDING ? static_cast<double>(pending_.capacity()) : opt_.get(row->id);
    return NPGPE_OK;
}

npgpe_status Engine::refuse_if_started(const char *what, Error &err) const noexcept
{
    if (started())
        return err.fail(NPGPE_ESTATE, "%s can only change before the first sample of a batch "
                        "(%zu of this batch asked)", what, asked_);
    return NPGPE_OK;
}

// Antithetic sampling with the batch size create fixed.
npgpe_status Engine::check_antithetic_batch(bool antithetic, Error &err) const noexcept
{
    if (antithetic && batch_ % 2 != 0)
        return err.fail(NPGPE_EINVAL, "antithetic sampling needs an even batch_size, got %zu", batch_);
    return NPGPE_OK;
}

// The checks that tie one settable option to another. The setters leave
// them to the start of a batch, so that any order of the same calls ends in
// the same state; a checkpoint's options pass them too (check_options).
npgpe_status Engine::check_configuration(Error &err) const noexcept
{
    if (npgpe_status s = check_antithetic_batch(opt_.antithetic, err))
        return s;
    if (opt_.antithetic && pending_.capacity() % 2 != 0)
        return err.fail(NPGPE_EINVAL, "antithetic sampling needs an even max_pending, got %zu", pending_.capacity());
    if (newton() && opt_.double_sampling && units() < 2)
        return err.fail(NPGPE_EINVAL, "double sampling needs at least one %s in each half of the "
                        "batch; batch_size %zu is too small", opt_.antithetic ? "antithetic pair" : "sample", batch_);
    const std::size_t p = RegressionEstimator::coefficients(dim());
    if (opt_.estimator == NPGPE_ESTIMATOR_REGRESSION && batch_ < p && !reuse())
        return err.fail(NPGPE_EINVAL, "the regression estimator needs batch_size >= %zu, the number of "
                        "its coefficients, or sample reuse; got batch_size %zu and sample_reuse 0", p, batch_);
    return NPGPE_OK;
}

// The behaviour of each option beyond its row's checks.
npgpe_status Engine::apply_option(npgpe_option o, double value, Error &err)
{
    const bool on = value != 0.0;
    switch (o) {
    case NPGPE_OPTION_ANTITHETIC: // max_pending and double sampling: check_configuration
        if (npgpe_status s = check_antithetic_batch(on, err))
            return s;
        break;
    case NPGPE_OPTION_MAX_PENDING:
        return resize_pending(static_cast<std::size_t>(value));
    case NPGPE_OPTION_ESTIMATOR:
        if (npgpe_status s = prepare_estimator(static_cast<npgpe_estimator>(static_cast<long>(value)), err))
            return s;
        break;
    case NPGPE_OPTION_STEP_CONTROL:
        search_.f0_known = false; // a line search evaluates the mean again
        break;
    case NPGPE_OPTION_SAMPLE_REUSE:
        if (npgpe_status s = resize_ring(static_cast<std::size_t>(value), err))
            return s;
        break;
    default:
        break;
    }
    opt_.store(o, value);
    return NPGPE_OK;
}

// Antithetic sampling's even max_pending is check_configuration's.
npgpe_status Engine::resize_pending(std::size_t max_pending)
{
    PendingSamples fresh(dist_.dim(), max_pending); // may throw: nothing has changed yet
    pending_ = std::move(fresh);
    return NPGPE_OK;
}

npgpe_status Engine::prepare_estimator(npgpe_estimator e, Error &err)
{
    if (e != NPGPE_ESTIMATOR_REGRESSION)
        return NPGPE_OK;
    if (dim() > RegressionEstimator::max_dim)
        return err.fail(NPGPE_EINVAL, "the regression estimator fits (d+1)(d+2)/2 coefficients and "
                        "accepts dim <= %zu, got %zu", RegressionEstimator::max_dim, dim());
    // A batch smaller than the fit needs sample reuse: check_configuration.
    if (!regr_.allocated()) {
        RegressionEstimator fresh(dist_.dim()); // may throw: nothing has changed yet
        regr_ = std::move(fresh);
    }
    return NPGPE_OK;
}

npgpe_status Engine::resize_ring(std::size_t m, Error &err)
{
    if (dim() > RegressionEstimator::max_dim)
        return err.fail(NPGPE_EINVAL, "sample reuse feeds the regression estimator, which accepts "
                        "dim <= %zu, got %zu", RegressionEstimator::max_dim, dim());
    const std::size_t p = RegressionEstimator::coefficients(dim()), least = std::max(p, batch_);
    if (m != 0 && m < least)
        return err.fail(NPGPE_EINVAL, "sample reuse keeps 0 or from max(batch_size, (d+1)(d+2)/2) = %zu "
                        "to %zu samples, got %zu", least, SampleRing::max_capacity, m);
    SampleRing fresh(dist_.dim(), m); // may throw: nothing has changed yet
    ring_ = std::move(fresh);
    return NPGPE_OK;
}

} // namespace libnpgpe
