// Integration of Eq. (3) over one hold interval with the rotor speeds fixed:
// GSL's rk8pd (Prince-Dormand 8(7)) with adaptive steps. The GSL workspaces
// are allocated once here, so integrating allocates nothing.
#pragma once

#include <gsl/gsl_odeiv2.h>

#include "models/quadrotor_dynamics.hpp"

namespace libnpgpe::models {

class ZohIntegrator {
public:
    // Default tolerances of the step-size control on the state y:
    // |err_i| <= abs_tol + rel_tol |y_i|.
    static constexpr double default_abs_tol = 1e-9;
    static constexpr double default_rel_tol = 1e-9;
    // The tolerances a handle accepts: abs_tol in [min_abs_tol, max_tol],
    // rel_tol in [0, max_tol].
    static constexpr double min_abs_tol = 1e-14;
    static constexpr double max_tol = 1e-2;
    // Steps (accepted or rejected) allowed in one interval before giving up.
    static constexpr unsigned long max_steps = 100000;
    // |theta| at which integration stops, short of the Euler singularity at pi/2.
    static constexpr double theta_limit = 1.5;

    ZohIntegrator(); // throws std::bad_alloc
    ~ZohIntegrator();
    ZohIntegrator(const ZohIntegrator &) = delete;
    ZohIntegrator &operator=(const ZohIntegrator &) = delete;

    // Tolerances already validated (abs_tol > 0, rel_tol >= 0).
    void set_tolerances(double abs_tol, double rel_tol) noexcept;
    double abs_tol() const { return abs_tol_; }
    double rel_tol() const { return rel_tol_; }

    // Forgets the step size learnt so far: the next advance starts from
    // `first_step`, so that a flight does not depend on the flights before it.
    void restart(double first_step) noexcept;

    // Advances state by duration > 0 with omega held. On failure (non-finite
    // state or derivative, tolerance not met) returns false, state unspecified.
    bool advance(const QuadrotorParameters &par, double *state, const double *omega,
                 double duration) noexcept;

    // Right-hand-side evaluations since the last restart (the stepper's work, for profiling).
    unsigned long evaluations() const { return evaluations_; }

private:
    void release() noexcept;
    static int rhs(double t, const double y[], double dydt[], void *self) noexcept;

    gsl_odeiv2_step *step_ = nullptr;
    gsl_odeiv2_control *control_ = nullptr;
    gsl_odeiv2_evolve *evolve_ = nullptr;
    gsl_odeiv2_system system_{};
    RotorTerms rotor_{}; // of the interval being integrated
    unsigned long evaluations_ = 0;
    double h_ = 0.01;
    double abs_tol_ = default_abs_tol;
    double rel_tol_ = default_rel_tol;
};

} // namespace libnpgpe::models
