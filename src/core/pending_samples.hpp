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
public:
    static constexpr int slot_bits = 24;
    static constexpr std::size_t max_capacity = std::size_t(1) << slot_bits;
    static constexpr std::int32_t none = -1;
    // Sequence numbers run from 1 to max_seq - 1: above them an id would
    // lose its high bits, so a handle that has used them all asks no more.
    static constexpr std::uint64_t max_seq = std::uint64_t(1) << (64 - slot_bits);

    PendingSamples(Eigen::Index dim, std::size_t capacity); // throws std::bad_alloc

    std::size_t capacity() const noexcept { return ids_.size(); }
    std::size_t in_use() const noexcept { return capacity() - run_ - free_.size(); }
    bool full() const noexcept { return run_ == 0 && free_.empty(); }

    // Takes a free slot for the sample with sequence number `seq` (>= 1) and
    // position `index` in its batch; returns the slot. Needs !full().
    std::int32_t acquire(std::uint64_t seq, std::size_t index) noexcept;
    void release(std::int32_t slot) noexcept;
    // Frees every slot: O(1) when none is occupied (the usual end of a
    // batch, every sample told), O(capacity) otherwise.
    void release_all() noexcept;

    // The slot of a pending, not yet told sample, or `none`.
    std::int32_t find_untold(std::uint64_t id) const noexcept;
    // The occupied, untold slot with the lowest place in its batch, or `none`.
    std::int32_t first_untold() const noexcept;
    // How many occupied, untold slots have a place in [first, last). O(capacity).
    std::size_t untold_between(std::size_t first, std::size_t last) const noexcept;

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

    // Only occupied slots are stored, in increasing order, then the stack of
    // free slots, whose bottom is usually the run capacity-1, capacity-2, ...
    // left by release_all() and is stored as its length (core/checkpoint_io.hpp).
    // The table is sized by its owner before a read.
    template <class Io>
    void fields(Io &io);

    // After a load: nullptr if every occupied slot holds a sample with a
    // sequence number in [first_seq, next_seq) at its place seq - first_seq,
    // told and linked only within antithetic pairs (`pairs`), and the free
    // stack lists each free slot once; else what is wrong. Allocates.
    const char *check(std::uint64_t first_seq, std::uint64_t next_seq, bool pairs) const;

private:
    std::vector<std::uint64_t> ids_; // 0 marks a free slot
    std::vector<std::size_t> index_;
    std::vector<unsigned char> told_;
    std::vector<double> ret_;
    std::vector<std::int32_t> partner_;
    std::vector<unsigned char> claimed_;
    // The stack of free slots: at its bottom the run capacity-1, ...,
    // capacity-run_ (release_all() leaves all of them, so that slots are
    // handed out 0, 1, 2, ...), above it the slots of free_ (capacity
    // reserved once), released since.
    std::size_t run_ = 0;
    std::vector<std::int32_t> free_;
    Eigen::MatrixXd z_;              // standardized perturbation, one column per slot
};

template <class Io>
void PendingSamples::fields(Io &io)
{
    const std::size_t cap = capacity();
    std::uint64_t used = in_use();
    io.u64("in_use", used);
    if constexpr (Io::reading) {
        if (used > cap)
            return io.fail("checkpoint holds %llu pending samples in a table of %zu",
                           static_cast<unsigned long long>(used), cap);
    }
    std::size_t cursor = 0, previous = 0;
    for (std::uint64_t k = 0, n = io.repeat("in_use", used); k < n; ++k) {
        std::uint32_t slot = 0;
        if constexpr (!Io::reading) {
            while (ids_[cursor] == 0)
                ++cursor;
            slot = static_cast<std::uint32_t>(cursor++);
        }
        io.u32("slot", slot);
        if constexpr (Io::reading) {
            if (!io.ok())
                return;
            if (slot >= cap || (k > 0 && slot <= previous))
                return io.fail("checkpoint's pending table lists slot %u out of order or beyond its "
                               "capacity %zu", static_cast<unsigned>(slot), cap);
            previous = slot;
        }
        io.u64("id", ids_[slot]);
        io.count("index", index_[slot]);
        io.byte_flag("told", told_[slot]);
        io.f64("ret", ret_[slot]);
        io.slot("partner", partner_[slot]);
        io.f64s("z", z_.col(static_cast<Eigen::Index>(slot)), "dim");
        if constexpr (Io::reading) {
            if (ids_[slot] == 0)
                return io.fail("checkpoint's pending slot %u has id 0", static_cast<unsigned>(slot));
        }
    }
    io.end();

    // The stack's i-th slot from the bottom.
    const auto stacked = [&](std::size_t i) {
        return i < run_ ? static_cast<std::int32_t>(cap - 1 - i) : free_[i - run_];
    };
    const std::size_t stack_size = run_ + free_.size();
    std::uint64_t run = 0;
    if constexpr (!Io::reading)
        while (run < stack_size && stacked(run) == static_cast<std::int32_t>(cap - 1 - run))
            ++run;
    std::uint64_t rest = stack_size - run;
    io.u64("free_run", run);
    io.u64("free_rest", rest);
    if constexpr (Io::reading) {
        if (!io.ok())
            return;
        if (run > cap || rest > cap || run + rest != cap - used)
            return io.fail("checkpoint's free list (%llu + %llu slots) does not complement %llu "
                           "pending in %zu", static_cast<unsigned long long>(run),
                           static_cast<unsigned long long>(rest), static_cast<unsigned long long>(used), cap);
        free_.clear(); // its capacity stays reserved
        run_ = run;
    }
    for (std::uint64_t i = 0, n = io.repeat("free_rest", rest); i < n; ++i) {
        std::uint32_t s = 0;
        if constexpr (!Io::reading)
            s = static_cast<std::uint32_t>(stacked(run + i));
        io.u32("free_slot", s);
        if constexpr (Io::reading) {
            if (!io.ok())
                return;
            if (s >= cap)
                return io.fail("checkpoint's free list holds slot %u beyond %zu", static_cast<unsigned>(s), cap);
            free_.push_back(static_cast<std::int32_t>(s));
        }
    }
    io.end();
}

} // namespace libnpgpe
