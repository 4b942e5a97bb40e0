#include "core/sample_bound.hpp"

#include <cmath>
#include <limits>

namespace libnpgpe {

double hessian_sample_bound(std::size_t dim, const double *sigma, double gamma, std::size_t horizon,
                            double r_min, double r_max, double eps, double delta) noexcept
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (dim == 0 || !sigma || horizon == 0 || !(gamma >= 0.0 && gamma <= 1.0) ||
        !(r_min > 0.0 && r_max > r_min && std::isfinite(r_max)) || !(eps > 0.0 && std::isfinite(eps)) ||
        !(delta > 0.0 && delta < 1.0))
        return nan;
    double pairs = 0.0; // sum_{i <= j} 1 / (sigma_i^2 sigma_j^2)
    for (std::size_t i = 0; i < dim; ++i) {
        if (!(sigma[i] > 0.0 && std::isfinite(sigma[i])))
            return nan;
        for (std::size_t j = i; j < dim; ++j)
            pairs += 1.0 / (sigma[i] * sigma[i] * sigma[j] * sigma[j]);
    }
    // (1 - gamma^T) / (1 - gamma), the discounted horizon; T when gamma = 1
    const double horizon_sum = gamma == 1.0 ? static_cast<double>(horizon)
                                            : -std::expm1(static_cast<double>(horizon) * std::log(gamma)) /
                                                  (1.0 - gamma);
    return horizon_sum * horizon_sum / (eps * eps * delta) * (r_max * r_max - r_min * r_min) * pairs;
}

} // namespace libnpgpe
