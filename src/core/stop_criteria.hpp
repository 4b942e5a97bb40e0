// When an optimization should end (npgpe_should_stop): the settings of the
// stop criteria, the count of returns told, the best return told so far and
// its theta, the length of the last accepted step and the iterations since the
// best last improved. The engine reports each told return and each completed
// iteration; the reason is a pure function of this state.
#pragma once

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "core/error.hpp"
#include "npgpe.h"

namespace libnpgpe {

class StopCriteria {
public:
    static constexpr std::size_t default_patience = 20;

    explicit StopCriteria(Eigen::Index dim); // throws std::bad_alloc

    // Settings (0, +inf, 0 and 0 switch a criterion off).
    std::uint64_t max_evaluations = 0;
    double target = INFINITY;
    double xtol = 0.0;
    std::size_t patience = default_patience; // iterations without a new best

    // Checked setters: NPGPE_EINVAL with a message outside the domain.
    npgpe_status set_target(double t, Error &err) noexcept;
    npgpe_status set_xtol(double tol, Error &err) noexcept;

    // Whether any criterion can end a run.
    bool any_set() const noexcept
    {
        return max_evaluations > 0 || target < INFINITY || xtol > 0.0 || patience > 0;
    }

    // Asks the budget still allows, `outstanding` being asked and not yet told.
    std::uint64_t asks_allowed(std::uint64_t outstanding) const noexcept;

    // A told return; true if it is a new best, whose theta the caller then
    // writes to best_theta().
    bool observe(double ret) noexcept;
    Eigen::VectorXd &best_theta() noexcept { return best_theta_; }
    const Eigen::VectorXd &best_theta() const noexcept { return best_theta_; }
    bool has_best() const noexcept { return has_best_; }
    // Forgets the best (new bounds that exclude it): the next told return is the best.
    void forget_best() noexcept
    {
        has_best_ = improved_ = false;
        best_ = -INFINITY;
        best_theta_.setZero();
    }
    double best_return() const noexcept { return best_; }
    std::uint64_t evaluations() const noexcept { return evaluations_; }
    // Completed iterations since the best return last improved.
    std::size_t stale() const noexcept { return stale_; }

    // Around a step: the mean and sigma before it, then whether it completed
    // an iteration, the mean after it and whether the step was rejected.
    void begin_step(const Eigen::VectorXd &mu, const Eigen::VectorXd &sigma) noexcept;
    void end_iteration(const Eigen::VectorXd &mu, bool rejected) noexcept;

    // step_due: every return of the current phase is told, so that a step
    // needs no more evaluations (the budget then lets it be taken).
    npgpe_stop_reason reason(bool step_due) const noexcept;

    // Settings and state (core/checkpoint_io.hpp).
    template <class Io>
    void fields(Io &io)
    {
        io.u64("max_evaluations", max_evaluations);
        io.f64("target", target);
        io.f64("xtol", xtol);
        io.count("patience", patience);
        io.u64("evaluations", evaluations_);
        io.flag("has_best", has_best_);
        io.f64("best", best_);
        io.f64s("best_theta", best_theta_, "dim");
        io.f64("last_step", last_step_);
        io.count("stale", stale_);
        io.flag("improved", improved_);
    }
    // After a load: nullptr, or what no sequence of calls could have made.
    // (Whether the best theta lies in the bounds is the engine's to check.)
    const char *check() const noexcept;

private:
    std::uint64_t evaluations_ = 0;
    bool has_best_ = false;
    double best_ = -INFINITY;
    Eigen::VectorXd best_theta_;
    double last_step_ = INFINITY; // max_i |Delta mu_i| / sigma_i of the last accepted step
    std::size_t stale_ = 0;       // completed iterations since the best last improved
    bool improved_ = false;       // a new best during the current iteration
    Eigen::VectorXd mu_before_, sigma_before_;
};

} // namespace libnpgpe
