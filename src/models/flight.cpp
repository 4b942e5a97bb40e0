#include "models/flight.hpp"

#include <cmath>
#include <cstring>

namespace libnpgpe::models {

std::size_t FlightSetup::steps() const
{
    return std::size_t(std::floor(reference.duration() / settings.control_period * (1.0 + 1e-12)));
}

double tracking_distance(npgpe_distance d, const double *pos, const double *ref) noexcept
{
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double e = pos[c] - ref[c];
        sum += d == NPGPE_DISTANCE_L1 ? std::fabs(e) : e * e;
    }
    return sum;
}

namespace {

npgpe_flight_outcome check_envelope(const FlightSettings &set, const double *s,
                                    const double *ref) noexcept
{
    for (int i = 0; i < STATE_DIM; ++i)
        if (!std::isfinite(s[i]))
            return NPGPE_FLIGHT_DIVERGED_NONFINITE;
    if (std::fabs(s[PHI]) > set.max_tilt || std::fabs(s[THETA]) > set.max_tilt)
        return NPGPE_FLIGHT_DIVERGED_ATTITUDE;
    for (int c = 0; c < 3; ++c)
        if (std::fabs(s[c] - ref[c]) > set.max_position_error)
            return NPGPE_FLIGHT_DIVERGED_POSITION;
    return NPGPE_FLIGHT_COMPLETED;
}

void write_row(double *row, double t, const double *s, const double *ref) noexcept
{
    row[0] = t;
    std::memcpy(row + 1, s, STATE_DIM * sizeof(double));
    std::memcpy(row + 1 + STATE_DIM, ref, 3 * sizeof(double));
}

} // namespace

FlightResult fly(const FlightSetup &setup, ZohIntegrator &integrator, const double *gains,
                 double *rows) noexcept
{
    const FlightSettings &set = setup.settings;
    const std::size_t steps = setup.steps();
    const double dt = set.control_period;

    double s[STATE_DIM];
    std::memcpy(s, setup.initial_state, sizeof s);
    integrator.restart(dt);
    std::size_t cursor = 0;
    ReferencePoint ref = setup.reference.at(0.0, cursor);

    FlightResult res;
    if (rows)
        write_row(rows, 0.0, s, ref.pos);
    res.rows = 1;
    double weight = 1.0; // gamma^k
    std::size_t k = 0;
    npgpe_flight_outcome outcome = NPGPE_FLIGHT_COMPLETED;
    for (; k < steps; ++k) {
        double omega[4];
        cascaded_pd_control(setup.params, setup.shape, gains, s, ref, omega);
        const double t_next = double(k + 1) * dt;
        const bool ok = integrator.advance(setup.params, s, omega, dt);
        ref = setup.reference.at(t_next, cursor);
        if (!ok)
            outcome = NPGPE_FLIGHT_DIVERGED_INTEGRATOR;
        else
            outcome = check_envelope(set, s, ref.pos);
        if (outcome != NPGPE_FLIGHT_COMPLETED)
            break;
        res.ret -= weight * tracking_distance(set.distance, s, ref.pos);
        weight *= set.discount;
        if (rows)
            write_row(rows + res.rows * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS, t_next, s, ref.pos);
        ++res.rows;
    }
    res.outcome = outcome;
    res.time_flown = double(k) * dt;
    if (outcome != NPGPE_FLIGHT_COMPLETED) {
        // Steps k..steps-1 each score the worst reward inside the envelope.
        const double e[3] = {set.max_position_error, set.max_position_error,
                             set.max_position_error};
        const double zero[3] = {0.0, 0.0, 0.0};
        const double worst = tracking_distance(set.distance, e, zero);
        const std::size_t left = steps - k;
        const double weights = set.discount == 1.0
                                   ? double(left)
                                   : (1.0 - std::pow(set.discount, double(left))) /
                                         (1.0 - set.discount);
        res.ret -= weight * worst * weights;
    } else {
        res.time_flown = double(steps) * dt;
    }
    return res;
}

} // namespace libnpgpe::models
