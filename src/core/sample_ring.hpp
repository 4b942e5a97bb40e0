// The last M evaluations (theta, R) in a ring of fixed capacity allocated
// once, for the regression estimator to reuse: a sample stays useful after
// the mean has moved as long as it lies near the current search
// distribution, as the points of BOBYQA's interpolation set do.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace libnpgpe {

class SampleRing {
public:
    static constexpr std::size_t max_capacity = std::size_t(1) << 20;

    // dim parameters, room for `capacity` samples (0: no ring). Throws std::bad_alloc.
    SampleRing(Eigen::Index dim, std::size_t capacity);

    std::size_t capacity() const noexcept { return static_cast<std::size_t>(ret_.size()); }
    std::size_t size() const noexcept { return count_; }
    void clear() noexcept { head_ = count_ = 0; }

    // Stores a sample, overwriting the oldest one when full.
    void push(const Eigen::Ref<const Eigen::VectorXd> &theta, double ret) noexcept;

    // The k-th newest sample, k < size().
    Eigen::MatrixXd::ConstColXpr theta(std::size_t k) const noexcept { return theta_.col(slot(k)); }
    double ret(std::size_t k) const noexcept { return ret_[slot(k)]; }

private:
    friend class Checkpoint;
    Eigen::Index slot(std::size_t k) const noexcept
    {
        const std::size_t c = capacity();
        return static_cast<Eigen::Index>((head_ + c - 1 - k) % c);
    }

    Eigen::MatrixXd theta_; // one column per slot
    Eigen::VectorXd ret_;
    std::size_t head_ = 0, count_ = 0; // head_: the slot written next
};

} // namespace libnpgpe
