// The quadrotor a handle owns: parameters, controller shape, reference, start
// state, flight settings, the integrator workspace and the last flight's outcome.
#pragma once

#include <cstddef>

#include "npgpe.h"
#include "core/error.hpp"
#include "models/flight.hpp"

namespace libnpgpe::models {

class Quadrotor {
public:
    static constexpr std::size_t max_steps = 10000000; // control steps of one flight
    static constexpr double max_duration = 3600.0;     // s, reference and integrate()
    static constexpr double min_control_period = 1e-4; // s
    static constexpr double max_control_period = 1.0;  // s
    static constexpr std::size_t min_reference_points = 2;

    explicit Quadrotor(npgpe_distance d); // throws std::bad_alloc

    // Enum arguments arrive from C as raw integers (any value is a valid C
    // enum, not a valid C++ one): they are checked as such before conversion.
    static bool valid_distance(long d)
    {
        return d == NPGPE_DISTANCE_L1 || d == NPGPE_DISTANCE_L2_SQUARED;
    }
    static bool valid_reference(long r)
    {
        return r == NPGPE_QUADROTOR_REFERENCE_WAYPOINTS || r == NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT;
    }
    static bool known_parameter(long which)
    {
        return which >= NPGPE_QUADROTOR_MASS && which <= NPGPE_QUADROTOR_MAX_POSITION_ERROR;
    }

    // The check_* functions return NPGPE_OK, or NPGPE_EINVAL with why not in err.
    // Whether `value` is acceptable for the known parameter `which`.
    npgpe_status check_parameter(npgpe_quadrotor_parameter which, double value, Error &err) const;
    // Assumes check_parameter passed.
    void set_parameter(npgpe_quadrotor_parameter which, double value);
    double parameter(npgpe_quadrotor_parameter which) const;

    void set_distance(npgpe_distance d);

    // Whether the points make a reference for the current control period.
    npgpe_status check_reference(std::size_t n, const double *t, const double *xyz, Error &err) const;
    void set_reference(std::size_t n, const double *t, const double *xyz); // throws bad_alloc
    void use_reference(npgpe_quadrotor_reference which);                    // throws bad_alloc
    const ReferenceTrajectory &reference() const { return setup_.reference; }

    // Whether state (STATE_DIM doubles) can start a flight.
    npgpe_status check_initial_state(const double *state, Error &err) const;
    // state NULL restores the default start.
    void set_initial_state(const double *state);

    std::size_t steps() const { return setup_.steps(); }
    std::size_t trajectory_rows() const { return steps() + 1; } // the start and each step
    const FlightResult &last_flight() const { return last_; }
    FlightResult fly(const double *gains, double *rows);

    // For finite state (STATE_DIM) and omega (ROTOR_COUNT): dstate = Eq. (3).
    // NPGPE_EINVAL when |theta| is not below euler_singularity, NPGPE_ENUMERIC
    // when the derivative is not finite; dstate is written only on success.
    npgpe_status derivative(const double *state, const double *omega, double *dstate,
                            Error &err) const;
    // For finite state and omega: advances state by duration with omega held.
    // NPGPE_EINVAL when |theta| is not below the integrator's theta_limit or the
    // duration is not in (0, max_duration]; NPGPE_ENUMERIC when the
    // integration fails. state changes only on success.
    npgpe_status integrate(double *state, const double *omega, double duration, Error &err);

    const QuadrotorParameters &params() const { return setup_.params; }

private:
    void forget_last_flight() { last_ = FlightResult{}; }
    void replace_reference(ReferenceTrajectory &&ref);
    void place_default_start();

    FlightSetup setup_;
    ZohIntegrator integrator_;
    FlightResult last_;
    bool default_start_ = true;
};

} // namespace libnpgpe::models
