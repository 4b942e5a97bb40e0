// The gain that maximizes the finite-horizon closed form J(K).
#pragma once

#include "models/lqr_problem.hpp"

namespace libnpgpe::models {

struct GainSearch {
    bool ok = false;
    Matrix K;
    const char *why = ""; // when not ok
};

// n = m = 1: global on |theta| <= |A/B| (where every maximizer lies), grid then
// bisection on the analytic derivative. Otherwise Newton from `start` on the
// analytic gradient with a finite-difference Hessian (a local maximizer).
GainSearch finite_horizon_gain(const LqrProblem &lqr, const Matrix &start);

} // namespace libnpgpe::models
