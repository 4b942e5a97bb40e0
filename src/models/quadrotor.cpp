#include "models/quadrotor.hpp"

#include <cmath>
#include <cstring>
#include <utility>

namespace libnpgpe::models {

Quadrotor::Quadrotor(npgpe_distance d)
{
    setup_.settings.distance = d;
    integrator_.set_tolerances(ZohIntegrator::default_abs_tol, ZohIntegrator::default_rel_tol);
    place_default_start();
}

namespace {

npgpe_status too_many_steps(Error &err)
{
    return err.fail(NPGPE_EINVAL, "the flight would exceed %zu control steps", Quadrotor::max_steps);
}

// The field of a parameter other than the tolerances, which the integrator
// keeps; Setup is FlightSetup or const FlightSetup.
template <class Setup>
auto *field_of(Setup &s, npgpe_quadrotor_parameter which)
{
    switch (which) {
    case NPGPE_QUADROTOR_MASS: return &s.params.mass;
    case NPGPE_QUADROTOR_INERTIA_X: return &s.params.inertia_x;
    case NPGPE_QUADROTOR_INERTIA_Y: return &s.params.inertia_y;
    case NPGPE_QUADROTOR_INERTIA_Z: return &s.params.inertia_z;
    case NPGPE_QUADROTOR_ARM_LENGTH: return &s.params.arm_length;
    case NPGPE_QUADROTOR_THRUST_COEFF: return &s.params.thrust_coeff;
    case NPGPE_QUADROTOR_DRAG_COEFF: return &s.params.drag_coeff;
    case NPGPE_QUADROTOR_ROTOR_INERTIA: return &s.params.rotor_inertia;
    case NPGPE_QUADROTOR_GRAVITY: return &s.params.gravity;
    case NPGPE_QUADROTOR_OMEGA_MAX: return &s.params.omega_max;
    case NPGPE_QUADROTOR_CONTROL_PERIOD: return &s.settings.control_period;
    case NPGPE_QUADROTOR_DISCOUNT: return &s.settings.discount;
    case NPGPE_QUADROTOR_MAX_POSITION_ERROR: return &s.settings.max_position_error;
    case NPGPE_QUADROTOR_ABS_TOLERANCE:
    case NPGPE_QUADROTOR_REL_TOLERANCE: break;
    }
    return decltype(&s.params.mass)(nullptr);
}

} // namespace

npgpe_status Quadrotor::check_parameter(npgpe_quadrotor_parameter which, double v, Error &err) const
{
    const auto refuse = [&](const char *why) {
        return err.fail(NPGPE_EINVAL, "parameter %d = %g: %s", int(which), v, why);
    };
    if (!std::isfinite(v))
        return refuse("the value is not finite");
    switch (which) {
    case NPGPE_QUADROTOR_ROTOR_INERTIA:
    case NPGPE_QUADROTOR_GRAVITY:
        return v >= 0.0 ? NPGPE_OK : refuse("the value must be >= 0");
    case NPGPE_QUADROTOR_CONTROL_PERIOD:
        if (!(v >= min_control_period && v <= max_control_period))
            return err.fail(NPGPE_EINVAL, "the control period %g s does not lie in [%g, %g] s", v,
                            min_control_period, max_control_period);
        if (!(setup_.reference.duration() >= v))
            return refuse("the control period is longer than the reference");
        if (setup_.reference.duration() / v > double(max_steps))
            return too_many_steps(err);
        return NPGPE_OK;
    case NPGPE_QUADROTOR_DISCOUNT:
        return v > 0.0 && v <= 1.0 ? NPGPE_OK : refuse("the discount must lie in (0, 1]");
    case NPGPE_QUADROTOR_ABS_TOLERANCE:
        if (v >= ZohIntegrator::min_abs_tol && v <= ZohIntegrator::max_tol)
            return NPGPE_OK;
        return err.fail(NPGPE_EINVAL, "the absolute tolerance %g does not lie in [%g, %g]", v,
                        ZohIntegrator::min_abs_tol, ZohIntegrator::max_tol);
    case NPGPE_QUADROTOR_REL_TOLERANCE:
        if (v >= 0.0 && v <= ZohIntegrator::max_tol)
            return NPGPE_OK;
        return err.fail(NPGPE_EINVAL, "the relative tolerance %g does not lie in [0, %g]", v,
                        ZohIntegrator::max_tol);
    default:
        return v > 0.0 ? NPGPE_OK : refuse("the value must be > 0");
    }
}

void Quadrotor::set_parameter(npgpe_quadrotor_parameter which, double v)
{
    if (which == NPGPE_QUADROTOR_ABS_TOLERANCE)
        integrator_.set_tolerances(v, integrator_.rel_tol());
    else if (which == NPGPE_QUADROTOR_REL_TOLERANCE)
        integrator_.set_tolerances(integrator_.abs_tol(), v);
    else
        *field_of(setup_, which) = v;
    forget_last_flight();
}

double Quadrotor::parameter(npgpe_quadrotor_parameter which) const
{
    if (which == NPGPE_QUADROTOR_ABS_TOLERANCE)
        return integrator_.abs_tol();
    if (which == NPGPE_QUADROTOR_REL_TOLERANCE)
        return integrator_.rel_tol();
    return *field_of(setup_, which);
}

void Quadrotor::set_distance(npgpe_distance d)
{
    setup_.settings.distance = d;
    forget_last_flight();
}

npgpe_status Quadrotor::check_reference(std::size_t n, const double *t, const double *xyz,
                                        Error &err) const
{
    if (n < min_reference_points)
        return err.fail(NPGPE_EINVAL, "a reference needs at least %zu points", min_reference_points);
    if (t[0] != 0.0)
        return err.fail(NPGPE_EINVAL, "the reference must start at t[0] = 0");
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(t[i]) || !std::isfinite(xyz[3 * i]) || !std::isfinite(xyz[3 * i + 1]) ||
            !std::isfinite(xyz[3 * i + 2]))
            return err.fail(NPGPE_EINVAL, "reference point %zu is not finite", i);
        if (i > 0 && !(t[i] > t[i - 1]))
            return err.fail(NPGPE_EINVAL, "the reference times must increase strictly (t[%zu])", i);
    }
    if (t[n - 1] > max_duration)
        return err.fail(NPGPE_EINVAL, "the reference lasts %g s, longer than %g s", t[n - 1],
                        max_duration);
    if (t[n - 1] < setup_.settings.control_period)
        return err.fail(NPGPE_EINVAL, "the reference is shorter than one control period");
    if (t[n - 1] / setup_.settings.control_period > double(max_steps))
        return too_many_steps(err);
    return NPGPE_OK;
}

void Quadrotor::set_reference(std::size_t n, const double *t, const double *xyz)
{
    replace_reference(ReferenceTrajectory(n, t, xyz));
}

void Quadrotor::use_reference(npgpe_quadrotor_reference which)
{
    replace_reference(ReferenceTrajectory(which));
}

void Quadrotor::replace_reference(ReferenceTrajectory &&ref)
{
    setup_.reference = std::move(ref);
    if (default_start_)
        place_default_start();
    forget_last_flight();
}

void Quadrotor::place_default_start()
{
    std::memset(setup_.initial_state, 0, sizeof setup_.initial_state);
    const std::vector<double> &xyz = setup_.reference.points();
    for (int c = 0; c < 3; ++c)
        setup_.initial_state[c] = xyz[c];
}

npgpe_status Quadrotor::check_initial_state(const double *state, Error &err) const
{
    for (int i = 0; i < STATE_DIM; ++i)
        if (!std::isfinite(state[i]))
            return err.fail(NPGPE_EINVAL, "state[%d] is not finite", i);
    if (std::fabs(state[PHI]) > setup_.settings.max_tilt ||
        std::fabs(state[THETA]) > setup_.settings.max_tilt)
        return err.fail(NPGPE_EINVAL, "|phi| and |theta| must not exceed %g rad",
                        setup_.settings.max_tilt);
    return NPGPE_OK;
}

void Quadrotor::set_initial_state(const double *state)
{
    default_start_ = state == nullptr;
    if (state)
        std::memcpy(setup_.initial_state, state, sizeof setup_.initial_state);
    else
        place_default_start();
    forget_last_flight();
}

FlightResult Quadrotor::fly(const double *gains, double *rows)
{
    last_ = models::fly(setup_, integrator_, gains, rows);
    return last_;
}

npgpe_status Quadrotor::derivative(const double *state, const double *omega, double *dstate,
                                   Error &err) const
{
    if (!(std::fabs(state[THETA]) < euler_singularity))
        return err.fail(NPGPE_EINVAL, "|theta| = %g is not below pi/2 (%g rad)",
                        std::fabs(state[THETA]), euler_singularity);
    double d[STATE_DIM];
    quadrotor_derivative(setup_.params, state, omega, d);
    for (int i = 0; i < STATE_DIM; ++i)
        if (!std::isfinite(d[i]))
            return err.fail(NPGPE_ENUMERIC, "dstate[%d] is not finite", i);
    std::memcpy(dstate, d, sizeof d);
    return NPGPE_OK;
}

npgpe_status Quadrotor::integrate(double *state, const double *omega, double duration, Error &err)
{
    if (!(std::fabs(state[THETA]) < ZohIntegrator::theta_limit))
        return err.fail(NPGPE_EINVAL, "|theta| = %g is not below %g rad", std::fabs(state[THETA]),
                        ZohIntegrator::theta_limit);
    if (!(duration > 0.0 && duration <= max_duration))
        return err.fail(NPGPE_EINVAL, "duration %g is not in (0, %g] s", duration, max_duration);
    double work[STATE_DIM];
    std::memcpy(work, state, sizeof work);
    integrator_.restart(std::fmin(duration, setup_.settings.control_period));
    if (!integrator_.advance(setup_.params, work, omega, duration))
        return err.fail(NPGPE_ENUMERIC,
                        "the integration failed: the state left the finite range, |theta| "
                        "reached %g rad or rk8pd did not meet its tolerance within %lu steps",
                        ZohIntegrator::theta_limit, ZohIntegrator::max_steps);
    std::memcpy(state, work, sizeof work);
    return NPGPE_OK;
}

} // namespace libnpgpe::models
