#include "core/sample_ring.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

SampleRing::SampleRing(Eigen::Index dim, std::size_t capacity)
    : theta_(capacity ? dim : 0, static_cast<Eigen::Index>(capacity)),
      ret_(static_cast<Eigen::Index>(capacity)), evaluations_(capacity, 1),
      distance_(static_cast<Eigen::Index>(capacity))
{
    theta_.setZero();
    ret_.setZero();
}

void SampleRing::push(const Eigen::Ref<const Eigen::VectorXd> &theta, double ret, std::size_t evaluations) noexcept
{
    const Eigen::Index s = static_cast<Eigen::Index>(head_);
    theta_.col(s) = theta;
    ret_[s] = ret;
    evaluations_[head_] = evaluations;
    head_ = (head_ + 1) % capacity();
    if (count_ < capacity())
        ++count_;
}

double SampleRing::reach(const Eigen::VectorXd &mu, const Eigen::VectorXd &sigma, std::size_t n) const noexcept
{
    n = std::min(n, count_);
    if (n == 0)
        return 0.0;
    double *d = distance_.data();
    for (std::size_t k = 0; k < count_; ++k)
        d[k] = (theta(k) - mu).cwiseQuotient(sigma).squaredNorm();
    std::nth_element(d, d + (n - 1), d + count_);
    return std::sqrt(d[n - 1]);
}

} // namespace libnpgpe
