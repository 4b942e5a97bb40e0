// The last M evaluated points (theta, R, m) in a ring of fixed capacity
// allocated once, for the regression estimator to reuse: a sample stays
// useful after the mean has moved as long as it lies near the current search
// distribution, as the points of BOBYQA's interpolation set do. A point
// evaluated m times (a line search's candidate) is one sample whose return R
// is the mean of the m, so that repeats do not push the other points out.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace libnpgpe {

class SampleRing {
public:
    static constexpr std::size_t max_capacity = std::size_t(1) << 20;
    static constexpr std::size_t max_evaluations = std::size_t(1) << 20; // a candidate's (options.def)

    // dim parameters, room for `capacity` samples (0: no ring). Throws std::bad_alloc.
    SampleRing(Eigen::Index dim, std::size_t capacity);

    std::size_t capacity() const noexcept { return static_cast<std::size_t>(ret_.size()); }
    std::size_t size() const noexcept { return count_; }
    void clear() noexcept { head_ = count_ = 0; }

    // Stores a sample, the mean `ret` of `evaluations` >= 1 returns at theta,
    // overwriting the oldest one when full.
    void push(const Eigen::Ref<const Eigen::VectorXd> &theta, double ret, std::size_t evaluations = 1) noexcept;

    // The k-th newest sample, k < size().
    Eigen::MatrixXd::ConstColXpr theta(std::size_t k) const noexcept { return theta_.col(slot(k)); }
    double ret(std::size_t k) const noexcept { return ret_[slot(k)]; }
    std::size_t evaluations(std::size_t k) const noexcept { return evaluations_[static_cast<std::size_t>(slot(k))]; }

    // The smallest standardized distance |(theta - mu) ./ sigma| within
    // which the n nearest samples lie (all of them if n >= size(); 0 for an
    // empty ring or n = 0): O(size() dim) work, in workspace allocated with
    // the ring.
    double reach(const Eigen::VectorXd &mu, const Eigen::VectorXd &sigma, std::size_t n) const noexcept;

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
            if (io.since(4)) // version 3 and before: every sample one evaluation
                io.count("evaluations", evaluations_[k]);
            else
                evaluations_[k] = 1;
        }
        io.end();
    }
    // After a load: nullptr, or what makes a sample unusable.
    const char *check() const noexcept
    {
        for (std::size_t k = 0; k < count_; ++k)
            if (!theta(k).allFinite() || !std::isfinite(ret(k)))
                return "a reused sample is not finite";
            else if (evaluations(k) < 1 || evaluations(k) > max_evaluations)
                return "a reused sample's evaluations are out of range";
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
    std::vector<std::size_t> evaluations_;
    mutable Eigen::VectorXd distance_; // reach()'s workspace, no state
    std::size_t head_ = 0, count_ = 0; // head_: the slot written next
};

} // namespace libnpgpe
