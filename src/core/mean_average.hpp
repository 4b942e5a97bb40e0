// The average of the search means over the last fifth of the budget
// (npgpe_get_average_mean). Under noise the mean ends a run wandering about
// the optimum by steps the noise decided; the average of its last positions
// is nearer the optimum than any one of them (iterate averaging, Polyak and
// Juditsky 1992), and averaging a suffix of the run alone (Rakhlin, Shamir
// and Sridharan 2012) leaves out the descent: over the last half of the
// budget the points of a descent still under way pulled the average back
// (docs/beyond-the-paper.md, "The average of the last means").
// The window is the iterations completed once the returns told reach
// n - n / 5, n the budget; a new budget restarts it. The average is kept as
// a running mean, which stays finite for any finite means.
// It stands for a wandering about the optimum only while it lies within
// reach of the current mean: |a - m ./ sigma| / sqrt(d) at most the length
// sigma adaptation steers its steps towards (SigmaAdaptation::length and
// target, one sigma). The steps of a mean that wanders are of that length,
// and an average farther away averaged a descent, whose last point is the
// better answer (choose()).
#pragma once

#include <algorithm>
#include <cstdint>

#include <Eigen/Core>

#include "core/sigma_adaptation.hpp"

namespace libnpgpe {

class MeanAverage {
public:
    static constexpr std::uint64_t fraction = 5; // the window: the last 1/fraction of the budget
    static constexpr double reach = SigmaAdaptation::target; // in units of sigma

    explicit MeanAverage(Eigen::Index dim) : average_(Eigen::VectorXd::Zero(dim)) {} // throws std::bad_alloc

    // At the end of an iteration: the mean as the host sees it, the returns
    // told and the budget (0: none).
    void observe(const Eigen::VectorXd &mean, std::uint64_t told, std::uint64_t budget) noexcept
    {
        if (budget != budget_) {
            average_.setZero();
            count_ = 0;
            budget_ = budget;
        }
        if (budget == 0 || told < budget - budget / fraction)
            return;
        ++count_;
        average_ += (mean - average_) / static_cast<double>(count_);
    }
    // The iterations averaged (0: none yet, or no budget).
    std::uint64_t count() const noexcept { return count_; }
    // Whether it holds an average kept for this budget (one set since is a
    // new window: none yet).
    bool holds(std::uint64_t budget) const noexcept { return count_ > 0 && budget_ == budget; }
    // mean: the current mean, dim doubles, replaced by the average where it
    // holds one for this budget within reach of the mean.
    void choose(std::uint64_t budget, const Eigen::VectorXd &sigma, double *mean) const noexcept
    {
        if (holds(budget) &&
            SigmaAdaptation::length(average_ - Eigen::Map<const Eigen::VectorXd>(mean, average_.size()), sigma) <= reach)
            std::copy(average_.data(), average_.data() + average_.size(), mean);
    }

    template <class Io>
    void fields(Io &io)
    {
        io.u64("budget", budget_);
        io.u64("count", count_);
        io.f64s("mean", average_, "dim");
    }
    const char *check() const noexcept
    {
        return average_.allFinite() && (count_ == 0 || budget_ > 0) ? nullptr : "average mean out of range";
    }

private:
    Eigen::VectorXd average_;
    std::uint64_t count_ = 0, budget_ = 0;
};

} // namespace libnpgpe
