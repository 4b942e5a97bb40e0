// The modified Newton direction (Nocedal & Wright, ch. 3.4): with the
// symmetric Hessian estimate H = V diag(lambda) V^T, use
//   H' = V diag(-c_i) V^T,  c_i = max(|lambda_i|, delta_rel max|lambda|, k s_i),
// which is negative definite, so Delta = -H'^-1 g is always an ascent
// direction; where H is already negative definite enough, H' = H.
//
// s_i is the standard error of lambda_i, propagated from those of H's entries
// to first order (lambda_i + d lambda_i = v_i^T (H + dH) v_i, the distinct
// entries of dH taken as independent):
//   s_i^2 = 2 q^T S q - sum_j q_j^2 S_jj,   q = v_i .* v_i,  S = se(H) .^ 2.
// The noise term k s_i handles both ways a noisy estimate fails: a wrong
// sign (lambda_i > 0 from noise about a negative curvature) and the right
// sign with a magnitude within its noise, either of which makes 1/|lambda_i|
// a step far longer than the data support (Levenberg-Marquardt damping by
// the estimate's own uncertainty).
#pragma once

#include <algorithm>

#include <Eigen/Core>

#include "core/symmetric_eigen.hpp"

namespace libnpgpe {

class NewtonDirection {
public:
    explicit NewtonDirection(Eigen::Index dim)
        : eig_(dim), coeff_(dim), q_(dim, std::min<Eigen::Index>(dim, panel)),
          t_(dim, std::min<Eigen::Index>(dim, panel)), s2_(dim, dim), stderr_(dim)
    {
    }

    enum class Outcome { ok, zero_hessian, not_finite };

    struct Floor {
        double delta_rel = 1e-6;              // relative eigenvalue floor
        const Eigen::MatrixXd *stderr = nullptr; // standard errors of H's entries, or none
        double multiple = 0.0;                // k
    };

    // Writes Delta = -H'^-1 g and, in `modified` and `noise_limited`, whether
    // H had to be modified and whether its noise bounded a curvature.
    Outcome compute(const Eigen::MatrixXd &H, const Eigen::VectorXd &g, const Floor &floor,
                    Eigen::VectorXd &delta, bool &modified, bool &noise_limited) noexcept;

private:
    // Eigenvectors per matrix product in eigenvalue_stderrs(): S (d x d)
    // times a panel of their squares, one pass over S per panel.
    static constexpr Eigen::Index panel = 16;

    void eigenvalue_stderrs() noexcept; // into stderr_

    SymmetricEigen eig_;
    Eigen::VectorXd coeff_;
    Eigen::MatrixXd q_, t_; // a panel of q = v_i .* v_i, and S q
    Eigen::MatrixXd s2_;
    Eigen::VectorXd stderr_;
};

} // namespace libnpgpe
