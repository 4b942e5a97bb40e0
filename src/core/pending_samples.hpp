// Samples asked and not yet told, in a table of fixed capacity allocated once.
// An id carries its slot in its low 24 bits and a never-repeating sequence
// number above them, so a tell finds its sample in O(1) and an id from an
// earlier batch, or one never issued, is recognized as unknown.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace libnpgpe {

class PendingSamples {
    friend class Checkpoint; // serializes the table (core/checkpoint.hpp)

public:
    static constexpr int slot_bits = 24;
    static constexpr std::size_t max_capacity = std::size_t(1) << slot_bits;
    static constexpr std::int32_t none = -1;

    PendingSamples(Eigen::Index dim, std::size_t capacity); // throws std::bad_alloc

    std::size_t capacity() const noexcept { return ids_.size(); }
    std::size_t in_use() const noexcept { return capacity() - free_.size(); }
    bool full() const noexcept { return free_.empty(); }

    // Takes a free slot for the sample with sequence number `seq` (>= 1) and
    // position `index` in its batch; returns the slot. Needs !full().
    std::int32_t acquire(std::uint64_t seq, std::size_t index) noexcept;
    void release(std::int32_t slot) noexcept;
    void release_all() noexcept;

    // The slot of a pending, not yet told sample, or `none`.
    std::int32_t find_untold(std::uint64_t id) const noexcept;
    // The occupied, untold slot with the lowest place in its batch, or `none`.
    std::int32_t first_untold() const noexcept;

    std::uint64_t id(std::int32_t s) const noexcept { return ids_[s]; }
    std::size_t index(std::int32_t s) const noexcept { return index_[s]; }
    Eigen::MatrixXd::ColXpr z(std::int32_t s) noexcept { return z_.col(s); }
    Eigen::MatrixXd::ConstColXpr z(std::int32_t s) const noexcept { return z_.col(s); }

    // Antithetic pairs: a told sample may wait for its partner.
    bool told(std::int32_t s) const noexcept { return told_[s] != 0; }
    double told_return(std::int32_t s) const noexcept { return ret_[s]; }
    void mark_told(std::int32_t s, double ret) noexcept { told_[s] = 1; ret_[s] = ret; }
    std::int32_t partner(std::int32_t s) const noexcept { return partner_[s]; }
    void link(std::int32_t a, std::int32_t b) noexcept { partner_[a] = b; partner_[b] = a; }

    // Claims for a batch tell, so that an id repeated within one call is
    // caught before anything changes. Always cleared before the call returns.
    bool claimed(std::int32_t s) const noexcept { return claimed_[s] != 0; }
    void claim(std::int32_t s, bool on) noexcept { claimed_[s] = on ? 1 : 0; }

    static std::uint64_t make_id(std::uint64_t seq, std::int32_t slot) noexcept
    {
        return (seq << slot_bits) | static_cast<std::uint64_t>(slot);
    }

private:
    std::vector<std::uint64_t> ids_; // 0 marks a free slot
    std::vector<std::size_t> index_;
    std::vector<unsigned char> told_;
    std::vector<double> ret_;
    std::vector<std::int32_t> partner_;
    std::vector<unsigned char> claimed_;
    std::vector<std::int32_t> free_; // stack of free slots; capacity reserved once
    Eigen::MatrixXd z_;              // standardized perturbation, one column per slot
};

} // namespace libnpgpe
