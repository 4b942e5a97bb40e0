#include "core/recommended.hpp"

#include <algorithm>

#include "core/stall_restart.hpp"

namespace libnpgpe {

std::size_t Recommended::batch_size(std::size_t dim) noexcept
{
    const std::size_t n = dim + 1 + (dim + 1) % 2;
    return n < 4 ? 4 : n;
}

std::size_t Recommended::ring_size(std::size_t dim) noexcept
{
    return 6 * RegressionEstimator::coefficients(dim);
}

npgpe_status Recommended::apply(Engine &e, Error &err)
{
    // Room for a whole phase at once: up to two candidates of the most evaluations each.
    const std::size_t phase = 2 * Engine::max_adaptive_evaluations;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_MAX_PENDING, static_cast<double>(std::max(e.batch_size(), phase)), err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_ANTITHETIC, 1, err))
        return s;
    // The fit takes the batch whole: no halves, so that a batch of exact
    // returns can be one sample.
    if (npgpe_status s = e.set_option(NPGPE_OPTION_DOUBLE_SAMPLING, 0, err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_SAMPLE_REUSE, static_cast<double>(ring_size(e.dim())), err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_ESTIMATOR, NPGPE_ESTIMATOR_REGRESSION, err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_STEP_CONTROL, NPGPE_STEP_LINE_SEARCH, err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_ADAPTIVE_SAMPLING, 1, err))
        return s;
    if (npgpe_status s = e.set_option(NPGPE_OPTION_SIGMA_ADAPTATION, 1, err))
        return s;
    // Patience for the restarted search's stages: the default 20 ends a
    // run where its first stage would end (docs/beyond-the-paper.md, "The
    // patience of the recommended handle").
    e.stop_criteria().patience = StallRestart::patience();
    return NPGPE_OK;
}

} // namespace libnpgpe
