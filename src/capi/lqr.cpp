// The C API of the LQR model: argument checks, exception translation and calls
// into src/models. No algorithm lives here.
#include "npgpe.h"

#include <cmath>
#include <cstring>
#include <new>

#include "capi/guard.hpp"
#include "models/discounted_riccati.hpp"
#include "models/finite_horizon_gain.hpp"
#include "models/lqr_problem.hpp"

struct npgpe_lqr {
    libnpgpe::models::LqrProblem problem;
    mutable libnpgpe::Error err;

    template <class... Args>
    explicit npgpe_lqr(Args &&...args) : problem(std::forward<Args>(args)...) {}
};

namespace {

using libnpgpe::null_argument;
using libnpgpe::with_handle;
using libnpgpe::models::LqrProblem;
using libnpgpe::models::Matrix;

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

Matrix gain(const LqrProblem &p, const double *theta)
{
    return libnpgpe::models::RowMajorMap(theta, Eigen::Index(p.m()), Eigen::Index(p.n()));
}

void write_row_major(const Matrix &M, double *out)
{
    for (Eigen::Index i = 0; i < M.rows(); ++i)
        for (Eigen::Index j = 0; j < M.cols(); ++j)
            out[i * M.cols() + j] = M(i, j);
}

template <class Eval>
npgpe_status evaluate(const npgpe_lqr *q, const double *theta, double *ret, Eval &&eval)
{
    return with_handle(q, &npgpe_lqr::problem, [&](const LqrProblem &p, libnpgpe::Error &err) {
        if (const npgpe_status s = check_gain(p, err, theta))
            return s;
        if (!ret)
            return null_argument(err, "ret");
        *ret = eval(p, theta);
        return NPGPE_OK;
    });
}

// What npgpe_lqr_create refuses, and why (npgpe_lqr_validate_create).
npgpe_status check_create(libnpgpe::Error &err, size_t n, size_t m, const double *A, const double *B,
                          const double *Q, const double *R, const double *x0, double gamma,
                          size_t horizon)
{
    if (const char *why = LqrProblem::check(n, m, A, B, Q, R, x0, gamma, horizon))
        return err.fail(NPGPE_EINVAL, "%s", why);
    return NPGPE_OK;
}

} // namespace

extern "C" {

npgpe_status npgpe_lqr_create(npgpe_lqr **out, size_t n, size_t m, const double *A,
                              const double *B, const double *Q, const double *R,
                              const double *x0, double gamma, size_t horizon)
{
    return libnpgpe::create_checked(
        out, [&](libnpgpe::Error &err) { return check_create(err, n, m, A, B, Q, R, x0, gamma, horizon); },
        n, m, A, B, Q, R, x0, gamma, horizon);
}

npgpe_status npgpe_lqr_validate_create(size_t n, size_t m, const double *A, const double *B,
                                       const double *Q, const double *R, const double *x0,
                                       double gamma, size_t horizon, char *msg, size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) {
        return check_create(err, n, m, A, B, Q, R, x0, gamma, horizon);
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
        return p.closed_form_return(gain(p, K));
    });
}

npgpe_status npgpe_lqr_optimal_gain(const npgpe_lqr *q, double *theta_star)
{
    return with_handle(q, &npgpe_lqr::problem, [&](const LqrProblem &p, libnpgpe::Error &err) {
        if (!theta_star)
            return null_argument(err, "theta_star");
        const libnpgpe::models::RiccatiSolution ric = libnpgpe::models::discounted_riccati(p);
        const Matrix start = ric.ok ? ric.K : Matrix::Zero(Eigen::Index(p.m()), Eigen::Index(p.n()));
        if (p.x0.isZero(0.0)) { // J = 0 for every gain
            write_row_major(start, theta_star);
            return NPGPE_OK;
        }
        const libnpgpe::models::GainSearch best = libnpgpe::models::finite_horizon_gain(p, start);
        if (!best.ok)
            return err.fail(NPGPE_ENUMERIC, "%s", best.why);
        write_row_major(best.K, theta_star);
        return NPGPE_OK;
    });
}

npgpe_status npgpe_lqr_infinite_horizon_gain(const npgpe_lqr *q, double *theta, double *P)
{
    return with_handle(q, &npgpe_lqr::problem, [&](const LqrProblem &p, libnpgpe::Error &err) {
        if (!theta)
            return null_argument(err, "theta");
        const libnpgpe::models::RiccatiSolution ric = libnpgpe::models::discounted_riccati(p);
        if (!ric.ok)
            return err.fail(NPGPE_ENUMERIC,
                            "the discounted Riccati equation has no stabilizing solution "
                            "(doubling did not converge)");
        write_row_major(ric.K, theta);
        if (P)
            write_row_major(ric.P, P);
        return NPGPE_OK;
    });
}

size_t npgpe_lqr_state_dim(const npgpe_lqr *q) { return q ? q->problem.n() : 0; }
size_t npgpe_lqr_input_dim(const npgpe_lqr *q) { return q ? q->problem.m() : 0; }

const char *npgpe_lqr_last_error(const npgpe_lqr *q)
{
    return q ? q->err.text() : null_handle_message;
}

} // extern "C"
