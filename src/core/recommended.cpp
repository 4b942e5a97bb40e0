#include "core/recommended.hpp"

#include <algorithm>

namespace libnpgpe {

std::size_t Recommended::batch_size(std::size_t dim) noexcept
{
    const std::size_t n = dim + 1 + (dim + 1) % 2;
    return n < 4 ? 4 : n;
}

std::size_t Recommended::ring_size(std::size_t dim) noexcept
{
    return 3 * RegressionEstimator::coefficients(dim);
}

npgpe_status Recommended::apply(Engine &e, Error &err)
{
    // Room for a whole phase at once: up to two candidates of the most evaluations each.
    const std::size_t phase = 2 * Engine::max_adaptive_evaluations;
    if (npgpe_status s = e.set_max_pending(std::max(e.batch_size(), phase), err))
        return s;
    if (npgpe_status s = e.set_antithetic(true, err))
        return s;
    if (npgpe_status s = e.set_sample_reuse(ring_size(e.dim()), err))
        return s;
    if (npgpe_status s = e.set_estimator(NPGPE_ESTIMATOR_REGRESSION, err))
        return s;
    if (npgpe_status s = e.set_step_control(NPGPE_STEP_LINE_SEARCH, err))
        return s;
    if (npgpe_status s = e.set_adaptive_sampling(true, err))
        return s;
    return e.set_sigma_adaptation(true, err);
}

} // namespace libnpgpe
