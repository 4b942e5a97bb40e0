#include "core/sample_ring.hpp"

namespace libnpgpe {

SampleRing::SampleRing(Eigen::Index dim, std::size_t capacity)
    : theta_(capacity ? dim : 0, static_cast<Eigen::Index>(capacity)),
      ret_(static_cast<Eigen::Index>(capacity)), evaluations_(capacity, 1)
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

} // namespace libnpgpe
