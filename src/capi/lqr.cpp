// The C API of the LQR model: argument checks, exception translation and calls
// into src/models. No algorithm lives here.
#include "npgpe.h"

#include <cmath>

#include "capi/guard.hpp"
#include "capi/handle.hpp"
#include "models/discounted_riccati.hpp"
#include "models/finite_horizon_gain.hpp"
#include "models/lqr_problem.hpp"

struct npgpe_lqr : libnpgpe::Handle<libnpgpe::models::LqrProblem> {
    using Handle::Handle;
};

namespace {

using libnpgpe::null_argument;
using libnpgpe::with_handle;
using libnpgpe::models::LqrProblem;

const char null_handle_message[] = "the LQR handle is NULL";

// NPGPE_OK when theta holds a finite gain K (m x n, row-major).
npgpe_status check_gain(const LqrProblem &p, libnpgpe::Error &err, const double *theta)
{
    if (!theta)
        return null_argument(err, "theta");
    const std::size_t count = p.m() * p.n();
    for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(theta[i]))
            return err.fail(NPGPE_EINVAL, "theta[%zu] is not finite", i);
    return NPGPE_OK;
}

template <class Eval>
npgpe_status evaluate(const npgpe_lqr *q, const double *theta, double *ret, Eval &&eval)
{
    return with_handle(q, &npgpe_lqr::object, [&](const LqrProblem &p, libnpgpe::Error &err) {
        if (const npgpe_status s = check_gain(p, err, theta))
            return s;
        if (!ret)
            return null_argument(err, "ret");
        *ret = eval(p, theta);
        return NPGPE_OK;
    });
}

// Writes the gain K of `solve(p)` (ok, why, K) to `gain`, the argument
// named `name`, then lets `more` write the rest of the solution.
template <class Solve, class More>
npgpe_status solve_gain(const npgpe_lqr *q, double *gain, const char *name, Solve &&solve, More &&more)
{
    return with_handle(q, &npgpe_lqr::object, [&](const LqrProblem &p, libnpgpe::Error &err) {
        if (!gain)
            return null_argument(err, name);
        const auto solution = solve(p);
        if (!solution.ok)
            return err.fail(NPGPE_ENUMERIC, "%s", solution.why);
        libnpgpe::models::write_row_major(solution.K, gain);
        more(solution);
        return NPGPE_OK;
    });
}

} // namespace

extern "C" {

npgpe_status npgpe_lqr_create(npgpe_lqr **out, size_t n, size_t m, const double *A,
                              const double *B, const double *Q, const double *R,
                              const double *x0, double gamma, size_t horizon)
{
    return libnpgpe::create_checked(
        out, [&](libnpgpe::Error &err) { return LqrProblem::check(n, m, A, B, Q, R, x0, gamma, horizon, err); },
        n, m, A, B, Q, R, x0, gamma, horizon);
}

npgpe_status npgpe_lqr_validate_create(size_t n, size_t m, const double *A, const double *B,
                                       const double *Q, const double *R, const double *x0,
                                       double gamma, size_t horizon, char *msg, size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) {
        return LqrProblem::check(n, m, A, B, Q, R, x0, gamma, horizon, err);
    });
}

void npgpe_lqr_destroy(npgpe_lqr *q) { delete q; }

npgpe_status npgpe_lqr_return(const npgpe_lqr *q, const double *theta, double *ret)
{
    return evaluate(q, theta, ret,
                    [](const LqrProblem &p, const double *K) { return p.rollout_return(K); });
}

npgpe_status npgpe_lqr_closed_form_return(const npgpe_lqr *q, const double *theta, double *ret)
{
    return evaluate(q, theta, ret, [](const LqrProblem &p, const double *K) {
        return p.closed_form_return(p.gain(K));
    });
}

npgpe_status npgpe_lqr_optimal_gain(const npgpe_lqr *q, double *theta_star)
{
    return solve_gain(
        q, theta_star, "theta_star", [](const LqrProblem &p) { return libnpgpe::models::finite_horizon_gain(p); },
        [](const libnpgpe::models::GainSearch &) {});
}

npgpe_status npgpe_lqr_infinite_horizon_gain(const npgpe_lqr *q, double *theta, double *P)
{
    return solve_gain(
        q, theta, "theta", [](const LqrProblem &p) { return libnpgpe::models::discounted_riccati(p); },
        [P](const libnpgpe::models::RiccatiSolution &ric) {
            if (P)
                libnpgpe::models::write_row_major(ric.P, P);
        });
}

size_t npgpe_lqr_state_dim(const npgpe_lqr *q) { return q ? q->object.n() : 0; }
size_t npgpe_lqr_input_dim(const npgpe_lqr *q) { return q ? q->object.m() : 0; }

const char *npgpe_lqr_last_error(const npgpe_lqr *q)
{
    return q ? q->err.text() : null_handle_message;
}

} // extern "C"
