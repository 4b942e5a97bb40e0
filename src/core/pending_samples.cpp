#include "core/pending_samples.hpp"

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
    const std::int32_t s = free_.back();
    free_.pop_back();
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
    free_.clear();
    // Highest slot on top, so slots are handed out 0, 1, 2, ...
    for (std::size_t s = capacity(); s-- > 0;) {
        ids_[s] = 0;
        free_.push_back(static_cast<std::int32_t>(s));
    }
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

} // namespace libnpgpe
