// The average of the search means over the last fifth of a run
// (npgpe_get_average_mean). Under noise the mean ends a run wandering about
// the optimum by steps the noise decided; the average of its last positions
// is nearer the optimum than any one of them (iterate averaging, Polyak and
// Juditsky 1992), and averaging a suffix of the run alone (Rakhlin, Shamir
// and Sridharan 2012) leaves out the descent: over the last half of the
// budget the points of a descent still under way pulled the average back
// (docs/beyond-the-paper.md, "The average of the last means").
// With a budget n the window is the iterations completed once the returns
// told reach n - n / 5; a new budget restarts it. Without one the run may
// end at any T returns told, and a window starting at T - T / 5 would need
// every mean since then: instead windows start on a grid of counts of
// returns told that grows by a quarter, g_0 = 4, g_{j+1} = g_j + g_j / 4
// (integer division: 4, 5, 6, 7, 8, 10, 12, 15, ...), and the one used
// starts at the largest g_j <= T - T / 5, so that it spans the last fifth
// to the last 36 % of the returns. At most `windows` of them can be in use
// (the one chosen, and those that start in (T - T / 5, T], two at most
// since g_{j+2} > 5/4 g_j for every g_j >= 4), so they live in fixed slots.
// Each average is kept as a running mean, which stays finite for any
// finite means.
// An average stands for a wandering about the optimum only while it lies
// within reach of the current mean: |a - m ./ sigma| / sqrt(d) at most the
// length sigma adaptation steers its steps towards (SigmaAdaptation::length
// and target, one sigma). The steps of a mean that wanders are of that
// length, and an average farther away averaged a descent, whose last point
// is the better answer (choose()).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "core/sigma_adaptation.hpp"

namespace libnpgpe {

class MeanAverage {
public:
    static constexpr std::uint64_t fraction = 5; // the window: the last 1/fraction of the returns
    static constexpr double reach = SigmaAdaptation::target; // in units of sigma
    static constexpr std::uint64_t first_start = fraction - 1; // g_0
    static constexpr std::size_t windows = 3;                  // slots of the windows without a budget

    // The grid point after g (g >= first_start), saturating at the largest
    // count, which is its own successor.
    static constexpr std::uint64_t next_start(std::uint64_t g) noexcept
    {
        constexpr std::uint64_t most = ~std::uint64_t(0);
        return g > most - g / (fraction - 1) ? most : g + g / (fraction - 1);
    }

    // Throws std::bad_alloc.
    explicit MeanAverage(Eigen::Index dim)
        : average_(Eigen::VectorXd::Zero(dim)), slot_mean_(Eigen::MatrixXd::Zero(dim, windows))
    {
    }

    // At the end of an iteration: the mean as the host sees it, the returns
    // told and the budget (0: none).
    void observe(const Eigen::VectorXd &mean, std::uint64_t told, std::uint64_t budget) noexcept
    {
        if (budget != budget_) {
            average_.setZero();
            count_ = 0;
            budget_ = budget;
        }
        if (budget > 0 && told >= budget - budget / fraction)
            add(average_, count_, mean);
        if (told >= next_) { // a window starts: in the slot of the oldest
            const std::size_t k = oldest();
            slot_start_[k] = next_;
            slot_count_[k] = 0;
            skip_to(told);
        }
        for (std::size_t k = 0; k < windows; ++k)
            if (slot_start_[k] > 0) {
                auto col = slot_mean_.col(static_cast<Eigen::Index>(k));
                add(col, slot_count_[k], mean);
            }
    }
    // Moves the start of the next window past `told` returns (also after
    // loading a blob of a library without these windows, whose next one
    // then starts at the next grid point, not late).
    void skip_to(std::uint64_t told) noexcept
    {
        while (next_ <= told && next_ != next_start(next_))
            next_ = next_start(next_);
    }

    // The iterations averaged for the budget (0: none yet, or no budget).
    std::uint64_t count() const noexcept { return count_; }
    // The iterations of the longest window without a budget.
    std::uint64_t window_count() const noexcept
    {
        return *std::max_element(slot_count_, slot_count_ + windows);
    }
    // mean: the current mean, dim doubles, replaced by the average of the
    // window of `told` returns under `budget` where there is one, within
    // reach of the mean.
    void choose(std::uint64_t budget, std::uint64_t told, const Eigen::VectorXd &sigma, double *mean) const noexcept
    {
        const double *average = nullptr;
        if (budget > 0) {
            if (count_ > 0 && budget_ == budget)
                average = average_.data();
        } else {
            const std::uint64_t from = told - told / fraction;
            std::uint64_t latest = 0;
            for (std::size_t k = 0; k < windows; ++k)
                if (slot_count_[k] > 0 && slot_start_[k] <= from && slot_start_[k] > latest) {
                    latest = slot_start_[k];
                    average = slot_mean_.col(static_cast<Eigen::Index>(k)).data();
                }
        }
        const Eigen::Index d = average_.size();
        if (average && SigmaAdaptation::length(Eigen::Map<const Eigen::VectorXd>(average, d) -
                                                   Eigen::Map<const Eigen::VectorXd>(mean, d),
                                               sigma) <= reach)
            std::copy(average, average + d, mean);
    }

    template <class Io>
    void fields(Io &io)
    {
        io.u64("budget", budget_);
        io.u64("count", count_);
        io.f64s("mean", average_, "dim");
    }
    // Version 10 on: the windows without a budget.
    template <class Io>
    void window_fields(Io &io)
    {
        io.u64("next_start", next_);
        std::size_t slots = windows;
        io.count("windows", slots);
        if constexpr (Io::reading) {
            if (slots != windows)
                return io.fail("checkpoint's average mean has %zu windows, not %zu", slots, windows);
        }
        for (std::uint64_t k = 0, n = io.repeat("windows", slots); k < n; ++k) {
            io.u64("window_start", slot_start_[k]);
            io.u64("window_count", slot_count_[k]);
            io.f64s("window_mean", slot_mean_.col(static_cast<Eigen::Index>(k)), "dim");
        }
        io.end();
    }
    const char *check() const noexcept
    {
        if (!average_.allFinite() || (count_ > 0 && budget_ == 0) || !slot_mean_.allFinite())
            return "average mean out of range";
        if (!on_grid(next_))
            return "the next window of the average mean is off its grid";
        for (std::size_t k = 0; k < windows; ++k)
            if (slot_start_[k] > 0 && !(on_grid(slot_start_[k]) && slot_start_[k] < next_))
                return "a window of the average mean starts off its grid";
            else if (slot_start_[k] == 0 && slot_count_[k] > 0)
                return "an unused window of the average mean holds means";
        return nullptr;
    }

private:
    template <class Vector>
    static void add(Vector &&average, std::uint64_t &count, const Eigen::VectorXd &mean) noexcept
    {
        ++count;
        average += (mean - average) / static_cast<double>(count);
    }
    std::size_t oldest() const noexcept
    {
        return static_cast<std::size_t>(std::min_element(slot_start_, slot_start_ + windows) - slot_start_);
    }
    static bool on_grid(std::uint64_t g) noexcept
    {
        std::uint64_t x = first_start;
        while (x < g) // ends: the grid saturates at the largest count
            x = next_start(x);
        return x == g;
    }

    Eigen::VectorXd average_;
    std::uint64_t count_ = 0, budget_ = 0;
    Eigen::MatrixXd slot_mean_;                 // one column per window
    std::uint64_t slot_start_[windows] = {};    // 0: unused
    std::uint64_t slot_count_[windows] = {};
    std::uint64_t next_ = first_start;          // the grid point no window has started at yet
};

} // namespace libnpgpe
