#include "core/optimize_loop.hpp"

#include <cinttypes>
#include <vector>

namespace libnpgpe {

namespace {

npgpe_status evaluate(Engine &e, Objective f, void *user, const double *theta, uint64_t id, Error &err) noexcept
{
    const double r = f(theta, user);
    if (e.tell(id, r, err) != NPGPE_OK)
        return err.fail(NPGPE_ENUMERIC, "the objective returned %g for sample %" PRIu64 " (evaluation %"
                        PRIu64 "); the sample stays pending and every return told before is kept: "
                        "npgpe_optimize evaluates it again first, npgpe_discard_batch drops the batch",
                        r, id, e.stop_criteria().evaluations() + 1);
    return NPGPE_OK;
}

} // namespace

npgpe_status optimize(Engine &e, Objective f, void *user, npgpe_stop_reason *reason, Error &err)
{
    *reason = NPGPE_STOP_NONE;
    if (!e.stop_criteria().any_set())
        return err.fail(NPGPE_ESTATE, "no stop criterion is set, so the loop would not end: set one "
                        "(npgpe_set_max_evaluations, npgpe_set_target_return, npgpe_set_xtol, "
                        "npgpe_set_no_progress_iterations)");
    std::vector<double> theta(e.dim());
    uint64_t id = 0;
    while (e.first_untold(&id, theta.data())) // left by a failed call, or by the host
        if (npgpe_status s = evaluate(e, f, user, theta.data(), id, err))
            return s;
    for (;;) {
        if ((*reason = e.should_stop()) != NPGPE_STOP_NONE)
            return NPGPE_OK;
        npgpe_status s;
        if (e.asks_left() > 0) {
            if ((s = e.sample(theta.data(), &id, err)) == NPGPE_OK)
                s = evaluate(e, f, user, theta.data(), id, err);
        } else {
            s = e.step(err);
        }
        if (s != NPGPE_OK)
            return s;
    }
}

} // namespace libnpgpe
