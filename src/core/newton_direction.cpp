#include "core/newton_direction.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

NewtonDirection::Outcome NewtonDirection::compute(const Eigen::MatrixXd &H, const Eigen::VectorXd &g,
                                                  double delta_rel, Eigen::VectorXd &delta,
                                                  bool &modified) noexcept
{
    if (!eig_.compute(H) || !g.allFinite())
        return Outcome::not_finite;
    const Eigen::VectorXd &lambda = eig_.eigenvalues();
    const Eigen::MatrixXd &V = eig_.eigenvectors();
    const double largest = lambda.cwiseAbs().maxCoeff();
    if (!(largest > 0.0))
        return Outcome::zero_hessian;
    const double floor = delta_rel * largest;
    modified = false;
    coeff_.noalias() = V.transpose() * g;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
        const double curvature = std::max(std::fabs(lambda[i]), floor); // -lambda'_i
        modified = modified || lambda[i] > -floor;
        coeff_[i] /= curvature;
    }
    delta.noalias() = V * coeff_;
    return delta.allFinite() ? Outcome::ok : Outcome::not_finite;
}

} // namespace libnpgpe
