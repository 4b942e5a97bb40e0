// The modified Newton direction (Nocedal & Wright, ch. 3.4): with the
// symmetric Hessian estimate H = V diag(lambda) V^T, use
//   H' = V diag(-max(|lambda_i|, delta)) V^T,  delta = delta_rel * max |lambda|,
// which is negative definite, so Delta = -H'^-1 g is always an ascent
// direction; where H is already negative definite enough, H' = H.
#pragma once

#include <Eigen/Core>

#include "core/symmetric_eigen.hpp"

namespace libnpgpe {

class NewtonDirection {
public:
    explicit NewtonDirection(Eigen::Index dim) : eig_(dim), coeff_(dim) {}

    enum class Outcome { ok, zero_hessian, not_finite };

    // Writes Delta = -H'^-1 g and whether H had to be modified.
    Outcome compute(const Eigen::MatrixXd &H, const Eigen::VectorXd &g, double delta_rel,
                    Eigen::VectorXd &delta, bool &modified) noexcept;

private:
    SymmetricEigen eig_;
    Eigen::VectorXd coeff_;
};

} // namespace libnpgpe
