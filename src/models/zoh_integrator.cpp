#include "models/zoh_integrator.hpp"

#include "models/gsl_error_guard.hpp"

#include <cmath>
#include <new>

#include <gsl/gsl_errno.h>

// The type behind gsl_odeiv2_control_y_new: exported by libgsl (since 1.15)
// but not declared in gsl_odeiv2.h.
extern "C" {
extern const gsl_odeiv2_control_type *gsl_odeiv2_control_standard;
}

namespace libnpgpe::models {

ZohIntegrator::ZohIntegrator()
{
    {
        const GslErrorGuard quiet; // a failed allocation is NULL, not GSL's abort
        step_ = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, STATE_DIM);
        // Not gsl_odeiv2_control_y_new: GSL 2.7's version dereferences the
        // NULL of a failed allocation. Allocated then initialized, it is the same control.
        control_ = gsl_odeiv2_control_alloc(gsl_odeiv2_control_standard);
        evolve_ = gsl_odeiv2_evolve_alloc(STATE_DIM);
    }
    if (control_)
        set_tolerances(abs_tol_, rel_tol_);
    if (!step_ || !control_ || !evolve_) {
        release();
        throw std::bad_alloc();
    }
    system_ = gsl_odeiv2_system{&ZohIntegrator::rhs, nullptr, STATE_DIM, this};
}

ZohIntegrator::~ZohIntegrator() { release(); }

void ZohIntegrator::release() noexcept
{
    // The GSL free functions accept NULL.
    gsl_odeiv2_evolve_free(evolve_);
    gsl_odeiv2_control_free(control_);
    gsl_odeiv2_step_free(step_);
}

void ZohIntegrator::set_tolerances(double abs_tol, double rel_tol) noexcept
{
    abs_tol_ = abs_tol;
    rel_tol_ = rel_tol;
    // a_y = 1, a_dydt = 0: the control_y criterion. Valid values never reach GSL's error handler.
    gsl_odeiv2_control_init(control_, abs_tol, rel_tol, 1.0, 0.0);
}

void ZohIntegrator::restart(double first_step) noexcept
{
    h_ = first_step;
    evaluations_ = 0;
    gsl_odeiv2_step_reset(step_);
    gsl_odeiv2_evolve_reset(evolve_);
}

int ZohIntegrator::rhs(double, const double y[], double dydt[], void *self) noexcept
{
    auto *me = static_cast<ZohIntegrator *>(self);
    ++me->evaluations_;
    // Past |theta| = pi/2 the Euler kinematics are singular: let the step shrink or fail.
    if (!(std::fabs(y[THETA]) < theta_limit))
        return GSL_EBADFUNC;
    quadrotor_derivative(y, me->rotor_, dydt);
    for (int i = 0; i < STATE_DIM; ++i)
        if (!std::isfinite(dydt[i]))
            return GSL_EBADFUNC;
    return GSL_SUCCESS;
}

bool ZohIntegrator::advance(const QuadrotorParameters &par, double *state, const double *omega,
                            double duration) noexcept
{
    rotor_ = rotor_terms(par, omega);
    // GSL 2.7 reuses the last step's dydt_out as the next dydt_in while
    // count > 0; omega has changed since, so that derivative is stale.
    gsl_odeiv2_evolve_reset(evolve_);
    double t = 0.0;
    double h = std::fmin(h_, duration);
    for (unsigned long n = 0; t < duration; ++n) {
        if (n == max_steps)
            return false;
        // Same direction and dimension as allocated: evolve_apply never calls GSL's error handler.
        const int status = gsl_odeiv2_evolve_apply(evolve_, control_, step_, &system_, &t,
                                                   duration, &h, state);
        if (status != GSL_SUCCESS)
            return false;
    }
    // The step size carries over to the next interval; a truncated last step does not shrink it.
    h_ = h;
    for (int i = 0; i < STATE_DIM; ++i)
        if (!std::isfinite(state[i]))
            return false;
    return true;
}

} // namespace libnpgpe::models
