#include "core/newton_direction.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

double NewtonDirection::eigenvalue_stderr(Eigen::Index i) noexcept
{
    q_ = eig_.eigenvectors().col(i).cwiseAbs2();
    t_.noalias() = s2_ * q_;
    const double var = 2.0 * q_.dot(t_) - q_.cwiseAbs2().dot(s2_.diagonal());
    return var > 0.0 ? std::sqrt(var) : 0.0;
}

NewtonDirection::Outcome NewtonDirection::compute(const Eigen::MatrixXd &H, const Eigen::VectorXd &g,
                                                  const Floor &floor, Eigen::VectorXd &delta,
                                                  bool &modified, bool &noise_limited) noexcept
{
    if (!eig_.compute(H) || !g.allFinite())
        return Outcome::not_finite;
    const Eigen::VectorXd &lambda = eig_.eigenvalues();
    const Eigen::MatrixXd &V = eig_.eigenvectors();
    const bool noise = floor.stderr && floor.multiple > 0.0;
    if (noise) {
        if (!floor.stderr->allFinite())
            return Outcome::not_finite;
        s2_ = floor.stderr->cwiseAbs2();
    }
    const double largest = lambda.cwiseAbs().maxCoeff();
    const double relative = floor.delta_rel * largest;
    modified = noise_limited = false;
    coeff_.noalias() = V.transpose() * g;
    bool any = largest > 0.0;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
        const double noisy = noise ? floor.multiple * eigenvalue_stderr(i) : 0.0;
        const double curvature = std::max({std::fabs(lambda[i]), relative, noisy}); // -lambda'_i
        any = any || curvature > 0.0;
        modified = modified || lambda[i] > -std::max(relative, noisy);
        noise_limited = noise_limited || noisy > std::max(std::fabs(lambda[i]), relative);
        coeff_[i] = curvature > 0.0 ? coeff_[i] / curvature : 0.0;
    }
    if (!any)
        return Outcome::zero_hessian;
    delta.noalias() = V * coeff_;
    return delta.allFinite() ? Outcome::ok : Outcome::not_finite;
}

} // namespace libnpgpe
