#include "core/newton_direction.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

void NewtonDirection::eigenvalue_stderrs() noexcept
{
    const Eigen::MatrixXd &V = eig_.eigenvectors();
    const Eigen::Index d = V.cols();
    for (Eigen::Index first = 0; first < d; first += panel) {
        const Eigen::Index w = std::min(panel, d - first);
        auto q = q_.leftCols(w);
        auto t = t_.leftCols(w);
        q = V.middleCols(first, w).cwiseAbs2();
        // S is symmetric: entry (i, k) as the contiguous dot product S(:, i) . q(:, k).
        // Coefficient-based, since a blocked product allocates its workspace at large d.
        t.noalias() = s2_.transpose().lazyProduct(q);
        for (Eigen::Index k = 0; k < w; ++k) {
            const double var = 2.0 * q.col(k).dot(t.col(k)) - q.col(k).cwiseAbs2().dot(s2_.diagonal());
            stderr_[first + k] = var > 0.0 ? std::sqrt(var) : 0.0;
        }
    }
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
        eigenvalue_stderrs();
    }
    const double largest = lambda.cwiseAbs().maxCoeff();
    const double relative = floor.delta_rel * largest;
    modified = noise_limited = false;
    coeff_.noalias() = V.transpose() * g;
    bool any = largest > 0.0;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
        const double noisy = noise ? floor.multiple * stderr_[i] : 0.0;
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
