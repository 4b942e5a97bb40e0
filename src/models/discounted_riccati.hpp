// The infinite-horizon optimum of the discounted LQR: the stabilizing solution
// of the discounted algebraic Riccati equation and its gain.
#pragma once

#include "models/lqr_problem.hpp"

namespace libnpgpe::models {

constexpr int max_doublings = 100;

struct RiccatiSolution {
    bool ok = false;
    Matrix P; // n x n
    Matrix K; // m x n, u = K x
    const char *why = ""; // when not ok
};

// Structure-preserving doubling (Chu, Fan, Lin 2005) on the undiscounted
// equation of (sqrt(gamma) A, sqrt(gamma) B, Q, R):
//   A_{k+1} = A_k (I + G_k H_k)^-1 A_k,  G_{k+1} = G_k + A_k (I + G_k H_k)^-1 G_k A_k^T,
//   H_{k+1} = H_k + A_k^T H_k (I + G_k H_k)^-1 A_k,  H_k -> P quadratically.
// ok is false when it does not converge within max_doublings or the gain does
// not stabilize sqrt(gamma) (A + B K).
RiccatiSolution discounted_riccati(const LqrProblem &lqr);

} // namespace libnpgpe::models
