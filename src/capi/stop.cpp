// The C API of the stop criteria, the best point so far, the bounds and the
// whole loop (npgpe_optimize): argument checks and calls into the core.
#include "npgpe.h"

#include <cmath>
#include <cstring>

#include "capi/guard.hpp"
#include "capi/handle.hpp"
#include "core/engine.hpp"
#include "core/optimize_loop.hpp"

using libnpgpe::get_value;
using libnpgpe::null_argument;
using libnpgpe::raw_enum;
using libnpgpe::with_handle;

extern "C" {

npgpe_status npgpe_set_max_evaluations(npgpe *h, uint64_t n)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &) {
        e.stop_criteria().max_evaluations = n;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_set_target_return(npgpe *h, double target)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.stop_criteria().set_target(target, err); });
}

npgpe_status npgpe_set_xtol(npgpe *h, double tol)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.stop_criteria().set_xtol(tol, err); });
}

npgpe_status npgpe_set_no_progress_iterations(npgpe *h, size_t n)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &) {
        e.stop_criteria().patience = n;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_max_evaluations(const npgpe *h, uint64_t *n)
{
    return get_value(h, n, "n", [](const libnpgpe::Engine &e) { return e.stop_criteria().max_evaluations; });
}

npgpe_status npgpe_get_target_return(const npgpe *h, double *target)
{
    return get_value(h, target, "target", [](const libnpgpe::Engine &e) { return e.stop_criteria().target; });
}

npgpe_status npgpe_get_xtol(const npgpe *h, double *tol)
{
    return get_value(h, tol, "tol", [](const libnpgpe::Engine &e) { return e.stop_criteria().xtol; });
}

npgpe_status npgpe_get_no_progress_iterations(const npgpe *h, size_t *n)
{
    return get_value(h, n, "n", [](const libnpgpe::Engine &e) { return e.stop_criteria().patience; });
}

npgpe_stop_reason npgpe_should_stop(const npgpe *h)
{
    return h ? h->engine.should_stop() : NPGPE_STOP_NONE;
}

const char *npgpe_stop_reason_string(npgpe_stop_reason r)
{
    static const libnpgpe::Name names[] = {
        {NPGPE_STOP_NONE, "no stop criterion holds"},
        {NPGPE_STOP_MAX_EVALUATIONS, "the evaluation budget is spent"},
        {NPGPE_STOP_TARGET, "a return reached the target"},
        {NPGPE_STOP_XTOL, "the last step was below xtol"},
        {NPGPE_STOP_NO_PROGRESS, "the best return stopped improving"},
    };
    return libnpgpe::name_of(raw_enum(r), names, "unknown stop reason");
}

uint64_t npgpe_evaluations(const npgpe *h) { return h ? h->engine.stop_criteria().evaluations() : 0; }

npgpe_status npgpe_get_best(const npgpe *h, double *theta, double *ret)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        const libnpgpe::StopCriteria &c = e.stop_criteria();
        if (!c.has_best())
            return err.fail(NPGPE_ESTATE, "no return has been told yet");
        if (theta)
            std::memcpy(theta, c.best_theta().data(), e.dim() * sizeof(double));
        if (ret)
            *ret = c.best_return();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_average_mean(const npgpe *h, double *mean)
{
    return libnpgpe::get_into(h, mean, "mean", [](const libnpgpe::Engine &e, double *to) { e.average_mean(to); });
}

npgpe_status npgpe_set_bounds(npgpe *h, const double *lower, const double *upper)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_bounds(lower, upper, err); });
}

npgpe_status npgpe_get_bounds(const npgpe *h, double *lower, double *upper)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &) {
        const libnpgpe::BoxTransform &b = e.box();
        for (size_t i = 0; i < e.dim(); ++i) {
            const bool set = b.dim() == e.dim();
            if (lower)
                lower[i] = set ? b.lower()[Eigen::Index(i)] : -INFINITY;
            if (upper)
                upper[i] = set ? b.upper()[Eigen::Index(i)] : INFINITY;
        }
        return NPGPE_OK;
    });
}

npgpe_status npgpe_optimize(npgpe *h, npgpe_objective objective, void *user, npgpe_stop_reason *reason)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!objective)
            return null_argument(err, "objective");
        if (!reason)
            return null_argument(err, "reason");
        return libnpgpe::optimize(e, objective, user, reason, err);
    });
}

} // extern "C"
