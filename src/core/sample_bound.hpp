// Theorem IV.4 of the paper: samples for an eps-accurate Hessian estimate.
#pragma once

#include <cstddef>

namespace libnpgpe {

// NaN when an argument is outside its domain (see npgpe_hessian_sample_bound).
double hessian_sample_bound(std::size_t dim, const double *sigma, double gamma, std::size_t horizon,
                            double r_min, double r_max, double eps, double delta) noexcept;

} // namespace libnpgpe
