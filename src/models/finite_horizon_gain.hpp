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
// bisection on the analytic derivative. Otherwise Newton on the analytic
// gradient with a finite-difference Hessian (a local maximizer), started from
// the infinite-horizon gain, or from K = 0 where that does not exist. With
// x0 = 0 every gain is optimal (J = 0): the result is that starting gain.
GainSearch finite_horizon_gain(const LqrProblem &lqr);

} // namespace libnpgpe::models
