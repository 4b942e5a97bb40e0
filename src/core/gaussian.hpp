// The upper-level distribution N(theta | mu, Sigma), Sigma = diag(sigma^2),
// written in the standardized perturbation z = Sigma^-1/2 (theta - mu).
#pragma once

#include <Eigen/Core>

namespace libnpgpe {

struct Gaussian {
    Eigen::VectorXd mu;
    Eigen::VectorXd sigma;

    Gaussian(const double *mu0, const double *sigma0, Eigen::Index dim)
        : mu(Eigen::Map<const Eigen::VectorXd>(mu0, dim)),
          sigma(Eigen::Map<const Eigen::VectorXd>(sigma0, dim))
    {
    }

    Eigen::Index dim() const noexcept { return mu.size(); }

    // (core/checkpoint_io.hpp; Engine::validate checks what is loaded)
    template <class Io>
    void fields(Io &io)
    {
        io.f64s("mu", mu, "dim");
        io.f64s("sigma", sigma, "dim");
    }

    // theta = mu + sign * sigma .* z
    void theta(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double *out) const noexcept;

    // grad log N(theta | mu, Sigma) = Sigma^-1 (theta - mu) = z ./ sigma
    void grad_log_density(const Eigen::Ref<const Eigen::VectorXd> &z,
                          Eigen::Ref<Eigen::VectorXd> g) const noexcept;

    // G = g g^T + H log N = (z z^T - I) ./ (sigma sigma^T)   (Theorem IV.1)
    void hessian_log_term(const Eigen::Ref<const Eigen::VectorXd> &z,
                          Eigen::Ref<Eigen::MatrixXd> G) const noexcept;

    // |G|_F^2 for the same z in O(d), without forming G (for baselines fed
    // from samples that do not enter the Hessian estimate).
    double hessian_log_term_norm2(const Eigen::Ref<const Eigen::VectorXd> &z) const noexcept;

    // |g|^2 = |z ./ sigma|^2
    double grad_log_density_norm2(const Eigen::Ref<const Eigen::VectorXd> &z) const noexcept;
};

} // namespace libnpgpe
