#include "core/gaussian.hpp"

namespace libnpgpe {

void Gaussian::theta(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double *out) const noexcept
{
    Eigen::Map<Eigen::VectorXd>(out, dim()) = mu + sign * sigma.cwiseProduct(z);
}

void Gaussian::grad_log_density(const Eigen::Ref<const Eigen::VectorXd> &z,
                                Eigen::Ref<Eigen::VectorXd> g) const noexcept
{
    g = z.cwiseQuotient(sigma);
}

void Gaussian::hessian_log_term(const Eigen::Ref<const Eigen::VectorXd> &z,
                                Eigen::Ref<Eigen::MatrixXd> G) const noexcept
{
    const Eigen::Index d = dim();
    for (Eigen::Index j = 0; j < d; ++j) {
        const double zj = z[j] / sigma[j];
        for (Eigen::Index i = 0; i < d; ++i)
            G(i, j) = z[i] * zj / sigma[i];
        G(j, j) -= 1.0 / (sigma[j] * sigma[j]);
    }
}

} // namespace libnpgpe
