// The quadrotor a handle owns: parameters, controller shape, reference, start
// state, flight settings, the integrator workspace and the last flight's outcome.
#pragma once

#include <cstddef>

#include "npgpe.h"
#include "models/flight.hpp"

namespace libnpgpe::models {

class Quadrotor {
public:
    static constexpr std::size_t max_steps = 10000000; // control steps of one flight
    static constexpr double max_duration = 3600.0;     // s, reference and integrate()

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

    // nullptr if `value` is acceptable for the known parameter `which`, else why not.
    const char *check_parameter(npgpe_quadrotor_parameter which, double value) const;
    // Assumes check_parameter passed.
    void set_parameter(npgpe_quadrotor_parameter which, double value);
    double parameter(npgpe_quadrotor_parameter which) const;

    void set_distance(npgpe_distance d);

    // nullptr if the points make a reference for the current control period.
    const char *check_reference(std::size_t n, const double *t, const double *xyz) const;
    void set_reference(std::size_t n, const double *t, const double *xyz); // throws bad_alloc
    void use_reference(npgpe_quadrotor_reference which);                    // throws bad_alloc
    const ReferenceTrajectory &reference() const { return setup_.reference; }

    // nullptr if state (12 doubles) can start a flight, else why not.
    const char *check_initial_state(const double *state) const;
    // state NULL restores the default start.
    void set_initial_state(const double *state);

    std::size_t steps() const { return setup_.steps(); }
    const FlightResult &last_flight() const { return last_; }
    FlightResult fly(const double *gains, double *rows);

    const QuadrotorParameters &params() const { return setup_.params; }
    bool integrate(double *state, const double *omega, double duration);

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
