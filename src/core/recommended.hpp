// The configuration npgpe_create_recommended gives a Newton handle: the
// regression estimator fitted on reused samples, antithetic pairs, a line
// search with adaptive candidate evaluations, and sigma adaptation bounded
// below by the noise. The batch is small (the ring supplies the rest of the
// fit), so that a step costs about d new evaluations instead of the
// (d+1)(d+2)/2 that determine a quadratic.
#pragma once

#include <cstddef>

#include "core/engine.hpp"

namespace libnpgpe {

struct Recommended {
    // New evaluations per step: the smallest even number >= d + 1 (and >= 4,
    // so that antithetic pairs and double sampling fit).
    static std::size_t batch_size(std::size_t dim) noexcept;
    // Samples kept for the fit: six times its coefficients. Near the optimum
    // of a noisy objective the mean stays and the ring's samples stay near
    // it, so the ring's size is what averages the noise out of the fit
    // (docs/beyond-the-paper.md, "A ring of 6 p samples").
    static std::size_t ring_size(std::size_t dim) noexcept;
    // The largest dim the configuration accepts (the regression estimator's).
    static std::size_t max_dim() noexcept { return RegressionEstimator::max_dim; }

    // Sets the options on a fresh handle; NPGPE_OK or the setter's status.
    static npgpe_status apply(Engine &e, Error &err);
};

} // namespace libnpgpe
