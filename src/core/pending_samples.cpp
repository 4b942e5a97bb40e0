#include "core/pending_samples.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe {

PendingSamples::PendingSamples(Eigen::Index dim, std::size_t capacity)
    : ids_(capacity, 0), index_(capacity, 0), told_(capacity, 0), ret_(capacity, 0.0),
      partner_(capacity, none), claimed_(capacity, 0), z_(dim, static_cast<Eigen::Index>(capacity))
{
    free_.reserve(capacity);
    release_all();
}

std::int32_t PendingSamples::acquire(std::uint64_t seq, std::size_t index) noexcept
{
    std::int32_t s;
    if (!free_.empty()) {
        s = free_.back();
        free_.pop_back();
    } else {
        s = static_cast<std::int32_t>(capacity() - run_);
        --run_;
    }
    ids_[s] = make_id(seq, s);
    index_[s] = index;
    told_[s] = 0;
    partner_[s] = none;
    return s;
}

void PendingSamples::release(std::int32_t s) noexcept
{
    ids_[s] = 0;
    free_.push_back(s); // never exceeds the reserved capacity
}

void PendingSamples::release_all() noexcept
{
    if (in_use() > 0) // a released slot's id is already 0
        std::fill(ids_.begin(), ids_.end(), std::uint64_t(0));
    free_.clear();
    run_ = capacity();
}

std::int32_t PendingSamples::find_untold(std::uint64_t id) const noexcept
{
    const std::uint64_t s = id & (max_capacity - 1);
    if (id == 0 || s >= capacity() || ids_[s] != id || told_[s])
        return none;
    return static_cast<std::int32_t>(s);
}

std::int32_t PendingSamples::first_untold() const noexcept
{
    std::int32_t best = none;
    for (std::size_t s = 0; s < capacity(); ++s)
        if (ids_[s] != 0 && !told_[s] && (best == none || index_[s] < index_[best]))
            best = static_cast<std::int32_t>(s);
    return best;
}

std::size_t PendingSamples::untold_between(std::size_t first, std::size_t last) const noexcept
{
    std::size_t n = 0;
    for (std::size_t s = 0; s < capacity(); ++s)
        n += ids_[s] != 0 && !told_[s] && index_[s] >= first && index_[s] < last;
    return n;
}

const char *PendingSamples::check(std::uint64_t first_seq, std::uint64_t next_seq, bool pairs) const
{
    const std::size_t cap = capacity();
    std::vector<unsigned char> free_seen(cap, 0);
    for (std::size_t s = cap - run_; s < cap; ++s) {
        if (ids_[s] != 0)
            return "free list lists an occupied slot";
        free_seen[s] = 1;
    }
    for (std::int32_t s : free_) {
        if (ids_[static_cast<std::size_t>(s)] != 0 || free_seen[static_cast<std::size_t>(s)])
            return "free list repeats a slot or lists an occupied one";
        free_seen[static_cast<std::size_t>(s)] = 1;
    }
    std::vector<std::size_t> places;
    places.reserve(in_use());
    for (std::size_t s = 0; s < cap; ++s) {
        if (ids_[s] == 0)
            continue;
        const std::uint64_t id = ids_[s], seq = id >> slot_bits;
        if ((id & (max_capacity - 1)) != s || seq < first_seq || seq >= next_seq || index_[s] != seq - first_seq)
            return "a pending id does not match its slot or its place in the batch";
        if (!z_.col(static_cast<Eigen::Index>(s)).allFinite())
            return "a pending perturbation is not finite";
        if (told_[s] && (!pairs || !std::isfinite(ret_[s])))
            return "a told sample still pending outside an antithetic pair, or its return is not finite";
        if (!pairs && partner_[s] != none)
            return "a sample has a partner outside antithetic sampling";
        places.push_back(index_[s]);
    }
    std::sort(places.begin(), places.end());
    if (std::adjacent_find(places.begin(), places.end()) != places.end())
        return "two pending samples share a place in the batch";
    return nullptr;
}

} // namespace libnpgpe
