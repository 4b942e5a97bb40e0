// One closed-loop flight: cascaded PD control at a fixed period, zero-order
// hold, rk8pd in between, the tracking reward and the divergence rule.
#pragma once

#include <cstddef>

#include "npgpe.h"
#include "models/cascaded_pd_controller.hpp"
#include "models/quadrotor_parameters.hpp"
#include "models/reference_trajectory.hpp"
#include "models/zoh_integrator.hpp"

namespace libnpgpe::models {

struct FlightSettings {
    double control_period = 0.01;      // s
    double discount = 1.0;             // gamma of the return
    double max_position_error = 10.0;  // m, per coordinate
    double max_tilt = 1.4;             // rad, |phi| and |theta|
    npgpe_distance distance = NPGPE_DISTANCE_L1;
};

struct FlightResult {
    double ret = 0.0;
    npgpe_flight_outcome outcome = NPGPE_FLIGHT_NONE;
    double time_flown = 0.0;
    std::size_t rows = 0; // trajectory rows written (when recording)
};

struct FlightSetup {
    QuadrotorParameters params;
    ControllerShape shape;
    FlightSettings settings;
    ReferenceTrajectory reference;
    double initial_state[STATE_DIM] = {};

    // Control steps of a full flight: floor(duration / period), guarded against rounding.
    std::size_t steps() const;
};

// d(xi, xi_ref) of the reward, r_k = -d.
double tracking_distance(npgpe_distance d, const double *pos, const double *ref) noexcept;

// Flies `gains` (6). With rows non-NULL, writes steps() + 1 rows of
// NPGPE_QUADROTOR_TRAJECTORY_COLUMNS doubles (fewer when the flight diverges).
FlightResult fly(const FlightSetup &setup, ZohIntegrator &integrator, const double *gains,
                 double *rows) noexcept;

} // namespace libnpgpe::models
