// The last M evaluations (theta, R) in a ring of fixed capacity allocated
// once, for the regression estimator to reuse: a sample stays useful after
// the mean has moved as long as it lies near the current search
// distribution, as the points of BOBYQA's interpolation set do.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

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

    // The filled slots 0 .. count - 1 (core/checkpoint_io.hpp): the ring is
    // sized by its owner before a read.
    template <class Io>
    void fields(Io &io)
    {
        io.count("head", head_);
        io.count("count", count_);
        if constexpr (Io::reading) {
            if (count_ > capacity() || (count_ < capacity() && head_ != count_) ||
                (capacity() > 0 && head_ >= capacity()))
                return io.fail("checkpoint's sample ring holds %zu samples at %zu in %zu slots", count_,
                               head_, capacity());
        }
        for (std::uint64_t k = 0, n = io.repeat("count", count_); k < n; ++k) {
            io.f64s("theta", theta_.col(static_cast<Eigen::Index>(k)), "dim");
            io.f64("ret", ret_[static_cast<Eigen::Index>(k)]);
        }
        io.end();
    }
    // After a load: nullptr, or what makes a sample unusable.
    const char *check() const noexcept
    {
        for (std::size_t k = 0; k < count_; ++k)
            if (!theta(k).allFinite() || !std::isfinite(ret(k)))
                return "a reused sample is not finite";
        return nullptr;
    }

private:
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
