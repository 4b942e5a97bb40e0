// The settings of an optimizer handle, with the defaults documented in npgpe.h.
#pragma once

#include <cstddef>

#include "npgpe.h"

namespace libnpgpe {

struct Options {
    npgpe_method method = NPGPE_NEWTON;
    double step_size = 1.0;                          // PGPE and natural only
    npgpe_baseline gradient_baseline = NPGPE_BASELINE_OPTIMAL;
    npgpe_baseline hessian_baseline = NPGPE_BASELINE_OPTIMAL;
    bool double_sampling = true;                     // Newton only
    bool antithetic = false;
    double eigen_floor = 1e-6;                       // delta_rel of the modified Newton step
    npgpe_estimator estimator = NPGPE_ESTIMATOR_SCORE;  // Newton only
    npgpe_step_control step_control = NPGPE_STEP_UNIT;  // Newton only
    bool sigma_adaptation = false;
    std::size_t candidate_evaluations = 1;            // returns averaged per candidate mean
    npgpe_safeguard safeguard = NPGPE_SAFEGUARD_NOISE; // Newton only
    bool baseline_split = true;                       // Newton with double sampling only
    std::size_t sample_reuse = 0;                     // ring of past samples for the fit (0: none)
    bool adaptive_sampling = false;                   // candidate evaluations from the noise estimate

    static constexpr std::size_t default_max_pending = 4096;
};

} // namespace libnpgpe
