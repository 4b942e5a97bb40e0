// The C API of the quadrotor model: argument checks, exception translation and
// calls into src/models. No physics lives here.
#include "npgpe.h"

#include <cmath>
#include <cstring>

#include "capi/guard.hpp"
#include "capi/handle.hpp"
#include "models/quadrotor.hpp"

struct npgpe_quadrotor : libnpgpe::Handle<libnpgpe::models::Quadrotor> {
    using Handle::Handle;
};

namespace {

using libnpgpe::null_argument;
using libnpgpe::raw_enum;
using libnpgpe::with_handle;
using libnpgpe::models::GAIN_COUNT;
using libnpgpe::models::Quadrotor;
using libnpgpe::models::ROTOR_COUNT;
using libnpgpe::models::STATE_DIM;

const char null_handle_message[] = "the quadrotor handle is NULL";

// NPGPE_OK when v (n doubles) is not NULL and all finite.
npgpe_status check_array(libnpgpe::Error &err, const char *name, const double *v, int n) noexcept
{
    if (!v)
        return null_argument(err, name);
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            return err.fail(NPGPE_EINVAL, "%s[%d] is not finite", name, i);
    return NPGPE_OK;
}

npgpe_status check_gains(libnpgpe::Error &err, const double *gains) noexcept
{
    return check_array(err, "gains", gains, GAIN_COUNT);
}

// state and omega of npgpe_quadrotor_derivative and _integrate.
npgpe_status check_state_and_speeds(libnpgpe::Error &err, const double *state,
                                    const double *omega) noexcept
{
    if (const npgpe_status s = check_array(err, "state", state, STATE_DIM))
        return s;
    return check_array(err, "omega", omega, ROTOR_COUNT);
}

// What npgpe_quadrotor_create (and its validate twin) and npgpe_quadrotor_set_distance refuse.
npgpe_status check_distance(libnpgpe::Error &err, const npgpe_distance &d) noexcept // raw until checked
{
    if (!Quadrotor::valid_distance(raw_enum(d)))
        return err.fail(NPGPE_EINVAL, "unknown distance d = %ld", raw_enum(d));
    return NPGPE_OK;
}

// What the parameter setter and getter refuse as `which`.
npgpe_status check_parameter_id(libnpgpe::Error &err, const npgpe_quadrotor_parameter &which) noexcept
{
    if (!Quadrotor::known_parameter(raw_enum(which)))
        return err.fail(NPGPE_EINVAL, "unknown parameter %ld", raw_enum(which));
    return NPGPE_OK;
}

} // namespace

extern "C" {

npgpe_status npgpe_quadrotor_create(npgpe_quadrotor **out, npgpe_distance d)
{
    return libnpgpe::create_checked(out, [&](libnpgpe::Error &err) { return check_distance(err, d); }, d);
}

npgpe_status npgpe_quadrotor_validate_create(npgpe_distance d, char *msg, size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) { return check_distance(err, d); });
}

void npgpe_quadrotor_destroy(npgpe_quadrotor *q) { delete q; }

npgpe_status npgpe_quadrotor_return(npgpe_quadrotor *q, const double gains[6], double *ret)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (const npgpe_status s = check_gains(err, gains))
            return s;
        if (!ret)
            return null_argument(err, "ret");
        *ret = m.fly(gains, nullptr).ret;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_trajectory(npgpe_quadrotor *q, const double gains[6], double *buf,
                                        size_t capacity, size_t *rows, double *ret)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (!rows)
            return null_argument(err, "rows");
        const std::size_t needed = m.trajectory_rows();
        if (!buf) {
            *rows = needed;
            return NPGPE_OK;
        }
        if (const npgpe_status s = check_gains(err, gains))
            return s;
        if (capacity < needed)
            return err.fail(NPGPE_EINVAL, "the buffer holds %zu rows, the flight needs %zu",
                            capacity, needed);
        const libnpgpe::models::FlightResult r = m.fly(gains, buf);
        *rows = r.rows;
        if (ret)
            *ret = r.ret;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_last_flight(const npgpe_quadrotor *q, npgpe_flight_outcome *outcome,
                                         double *time_flown)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](const Quadrotor &m, libnpgpe::Error &) {
        if (outcome)
            *outcome = m.last_flight().outcome;
        if (time_flown)
            *time_flown = m.last_flight().time_flown;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_derivative(const npgpe_quadrotor *q, const double state[12],
                                        const double omega[4], double dstate[12])
{
    return with_handle(q, &npgpe_quadrotor::object, [&](const Quadrotor &m, libnpgpe::Error &err) {
        if (!dstate)
            return null_argument(err, "dstate");
        if (const npgpe_status s = check_state_and_speeds(err, state, omega))
            return s;
        return m.derivative(state, omega, dstate, err);
    });
}

npgpe_status npgpe_quadrotor_integrate(npgpe_quadrotor *q, double state[12], const double omega[4],
                                       double duration)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (const npgpe_status s = check_state_and_speeds(err, state, omega))
            return s;
        return m.integrate(state, omega, duration, err);
    });
}

npgpe_status npgpe_quadrotor_set_parameter(npgpe_quadrotor *q, npgpe_quadrotor_parameter which,
                                           double value)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (const npgpe_status s = check_parameter_id(err, which))
            return s;
        const auto known = static_cast<npgpe_quadrotor_parameter>(raw_enum(which));
        if (const npgpe_status s = m.check_parameter(known, value, err))
            return s;
        m.set_parameter(known, value);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_get_parameter(const npgpe_quadrotor *q,
                                           npgpe_quadrotor_parameter which, double *value)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](const Quadrotor &m, libnpgpe::Error &err) {
        if (!value)
            return null_argument(err, "value");
        if (const npgpe_status s = check_parameter_id(err, which))
            return s;
        *value = m.parameter(static_cast<npgpe_quadrotor_parameter>(raw_enum(which)));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_distance(npgpe_quadrotor *q, npgpe_distance d)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (const npgpe_status s = check_distance(err, d))
            return s;
        m.set_distance(static_cast<npgpe_distance>(raw_enum(d)));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_reference(npgpe_quadrotor *q, size_t n, const double *t,
                                           const double *xyz)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (!t)
            return null_argument(err, "t");
        if (!xyz)
            return null_argument(err, "xyz");
        if (const npgpe_status s = m.check_reference(n, t, xyz, err))
            return s;
        m.set_reference(n, t, xyz);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_use_reference(npgpe_quadrotor *q, npgpe_quadrotor_reference which)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        const long raw = raw_enum(which);
        if (!Quadrotor::valid_reference(raw))
            return err.fail(NPGPE_EINVAL, "unknown reference %ld", raw);
        m.use_reference(static_cast<npgpe_quadrotor_reference>(raw));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_get_reference(const npgpe_quadrotor *q, double *t, double *xyz,
                                           size_t capacity, size_t *n)
{
    return with_handle(q, &npgpe_quadrotor::object, [&](const Quadrotor &m, libnpgpe::Error &err) {
        if (!n)
            return null_argument(err, "n");
        const libnpgpe::models::ReferenceTrajectory &ref = m.reference();
        if (!t && !xyz) {
            *n = ref.size();
            return NPGPE_OK;
        }
        if (!t)
            return null_argument(err, "t");
        if (!xyz)
            return null_argument(err, "xyz");
        if (capacity < ref.size())
            return err.fail(NPGPE_EINVAL, "capacity %zu is below the %zu reference points",
                            capacity, ref.size());
        std::memcpy(t, ref.times().data(), ref.size() * sizeof(double));
        std::memcpy(xyz, ref.points().data(), ref.points().size() * sizeof(double));
        *n = ref.size();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_initial_state(npgpe_quadrotor *q, const double state[12])
{
    return with_handle(q, &npgpe_quadrotor::object, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (state)
            if (const npgpe_status s = m.check_initial_state(state, err))
                return s;
        m.set_initial_state(state);
        return NPGPE_OK;
    });
}

const char *npgpe_quadrotor_last_error(const npgpe_quadrotor *q)
{
    return q ? q->err.text() : null_handle_message;
}

} // extern "C"
