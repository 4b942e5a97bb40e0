// The C API of the quadrotor model: argument checks, exception translation and
// calls into src/models. No physics lives here.
#include "npgpe.h"

#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>

#include "capi/guard.hpp"
#include "models/quadrotor.hpp"

struct npgpe_quadrotor {
    libnpgpe::models::Quadrotor model;
    mutable libnpgpe::Error err;

    explicit npgpe_quadrotor(npgpe_distance d) : model(d) {}
};

namespace {

using libnpgpe::null_argument;
using libnpgpe::raw_enum;
using libnpgpe::with_handle;
using libnpgpe::models::Quadrotor;

const char null_handle_message[] = "the quadrotor handle is NULL";

// Whether all n values are finite; if not, *bad is the first that is not.
bool all_finite(const double *v, std::size_t n, std::size_t *bad) noexcept
{
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) {
            *bad = i;
            return false;
        }
    return true;
}

npgpe_status check_gains(libnpgpe::Error &err, const double *gains) noexcept
{
    if (!gains)
        return null_argument(err, "gains");
    std::size_t bad;
    if (!all_finite(gains, 6, &bad))
        return err.fail(NPGPE_EINVAL, "gains[%zu] is not finite", bad);
    return NPGPE_OK;
}

// What npgpe_quadrotor_create refuses, and why (npgpe_quadrotor_validate_create).
npgpe_status check_create(libnpgpe::Error &err, const npgpe_distance &d) noexcept // raw until checked
{
    if (!Quadrotor::valid_distance(raw_enum(d)))
        return err.fail(NPGPE_EINVAL, "unknown distance d = %ld", raw_enum(d));
    return NPGPE_OK;
}

} // namespace

extern "C" {

npgpe_status npgpe_quadrotor_create(npgpe_quadrotor **out, npgpe_distance d)
{
    return libnpgpe::create_checked(out, [&](libnpgpe::Error &err) { return check_create(err, d); }, d);
}

npgpe_status npgpe_quadrotor_validate_create(npgpe_distance d, char *msg, size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) { return check_create(err, d); });
}

void npgpe_quadrotor_destroy(npgpe_quadrotor *q) { delete q; }

npgpe_status npgpe_quadrotor_return(npgpe_quadrotor *q, const double gains[6], double *ret)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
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
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (!rows)
            return null_argument(err, "rows");
        const std::size_t needed = m.steps() + 1;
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
    return with_handle(q, &npgpe_quadrotor::model, [&](const Quadrotor &m, libnpgpe::Error &) {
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
    return with_handle(q, &npgpe_quadrotor::model, [&](const Quadrotor &m, libnpgpe::Error &err) {
        if (!state)
            return null_argument(err, "state");
        if (!omega)
            return null_argument(err, "omega");
        if (!dstate)
            return null_argument(err, "dstate");
        std::size_t bad;
        if (!all_finite(state, 12, &bad))
            return err.fail(NPGPE_EINVAL, "state[%zu] is not finite", bad);
        if (!all_finite(omega, 4, &bad))
            return err.fail(NPGPE_EINVAL, "omega[%zu] is not finite", bad);
        if (!(std::fabs(state[7]) < M_PI / 2))
            return err.fail(NPGPE_EINVAL, "|theta| = %g is not below pi/2", std::fabs(state[7]));
        double d[12];
        libnpgpe::models::quadrotor_derivative(m.params(), state, omega, d);
        if (!all_finite(d, 12, &bad))
            return err.fail(NPGPE_ENUMERIC, "dstate[%zu] is not finite", bad);
        std::memcpy(dstate, d, sizeof d);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_integrate(npgpe_quadrotor *q, double state[12], const double omega[4],
                                       double duration)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (!state)
            return null_argument(err, "state");
        if (!omega)
            return null_argument(err, "omega");
        std::size_t bad;
        if (!all_finite(state, 12, &bad))
            return err.fail(NPGPE_EINVAL, "state[%zu] is not finite", bad);
        if (!all_finite(omega, 4, &bad))
            return err.fail(NPGPE_EINVAL, "omega[%zu] is not finite", bad);
        if (!(std::fabs(state[7]) < libnpgpe::models::ZohIntegrator::theta_limit))
            return err.fail(NPGPE_EINVAL, "|theta| = %g is not below %g rad", std::fabs(state[7]),
                            libnpgpe::models::ZohIntegrator::theta_limit);
        if (!(duration > 0.0 && duration <= Quadrotor::max_duration))
            return err.fail(NPGPE_EINVAL, "duration %g is not in (0, 3600] s", duration);
        if (!m.integrate(state, omega, duration))
            return err.fail(NPGPE_ENUMERIC,
                            "the integration failed: the state left the finite range, "
                            "|theta| reached 1.5 rad or rk8pd could not meet its tolerance");
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_parameter(npgpe_quadrotor *q, npgpe_quadrotor_parameter which,
                                           double value)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        const long raw = raw_enum(which);
        if (!Quadrotor::known_parameter(raw))
            return err.fail(NPGPE_EINVAL, "unknown parameter %ld", raw);
        const auto known = static_cast<npgpe_quadrotor_parameter>(raw);
        if (const char *why = m.check_parameter(known, value))
            return err.fail(NPGPE_EINVAL, "parameter %ld = %g: %s", raw, value, why);
        m.set_parameter(known, value);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_get_parameter(const npgpe_quadrotor *q,
                                           npgpe_quadrotor_parameter which, double *value)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](const Quadrotor &m, libnpgpe::Error &err) {
        if (!value)
            return null_argument(err, "value");
        const long raw = raw_enum(which);
        if (!Quadrotor::known_parameter(raw))
            return err.fail(NPGPE_EINVAL, "unknown parameter %ld", raw);
        *value = m.parameter(static_cast<npgpe_quadrotor_parameter>(raw));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_distance(npgpe_quadrotor *q, npgpe_distance d)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        const long raw = raw_enum(d);
        if (!Quadrotor::valid_distance(raw))
            return err.fail(NPGPE_EINVAL, "unknown distance %ld", raw);
        m.set_distance(static_cast<npgpe_distance>(raw));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_reference(npgpe_quadrotor *q, size_t n, const double *t,
                                           const double *xyz)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (!t)
            return null_argument(err, "t");
        if (!xyz)
            return null_argument(err, "xyz");
        if (const char *why = m.check_reference(n, t, xyz))
            return err.fail(NPGPE_EINVAL, "%s", why);
        m.set_reference(n, t, xyz);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_use_reference(npgpe_quadrotor *q, npgpe_quadrotor_reference which)
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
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
    return with_handle(q, &npgpe_quadrotor::model, [&](const Quadrotor &m, libnpgpe::Error &err) {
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
        std::memcpy(xyz, ref.points().data(), 3 * ref.size() * sizeof(double));
        *n = ref.size();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_quadrotor_set_initial_state(npgpe_quadrotor *q, const double state[12])
{
    return with_handle(q, &npgpe_quadrotor::model, [&](Quadrotor &m, libnpgpe::Error &err) {
        if (state)
            if (const char *why = m.check_initial_state(state))
                return err.fail(NPGPE_EINVAL, "%s", why);
        m.set_initial_state(state);
        return NPGPE_OK;
    });
}

const char *npgpe_quadrotor_last_error(const npgpe_quadrotor *q)
{
    return q ? q->err.text() : null_handle_message;
}

} // extern "C"
