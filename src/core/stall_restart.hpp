// A local search that has stalled, restarted wide. On a rough objective
// the Newton handle converges to an optimum at the scale of its sigma,
// which narrows after each rejected search and each short step, down to its
// lower bound (SigmaAdaptation::lo sigma0); there, on the quadrotor, nearly
// every search is rejected for the rest of the run while 10 to 50 % away
// the cost still falls (docs/beyond-the-paper.md, "The quadrotor").
// Once the returns are known exact (noise 0, so that a rejected search is
// not the noise's doing), a rejected search that finds every sigma_i at
// its lower bound and the best return unchanged for stale_iterations
// completed iterations restarts sigma at sigma0, once per run. From then on
// a rejected search leaves sigma as it is, where it halved it (halving led
// back into the optimum the run has stalled in), and long steps may widen
// it up to SigmaAdaptation::shape_hi sigma0; accepted steps narrow it by
// the length rule as before, so that a smooth optimum found after the
// restart is still reached at its precision.
//
// The restarted search goes in stages (since format version 11): a stage
// ends at a rejected search once stage_iterations completed iterations
// have passed since it began and as many without a new best return. A
// stage that found a new best has left the optimum it began in: the wider
// search pays on this objective, and from then on each stage that ends
// begins the next at a sigma widening times the last one's, up to
// SigmaAdaptation::shape_hi sigma0 (as each restart of IPOP-CMA-ES doubles
// its population: the scale the objective's roughness asks for is not
// known in advance). Until one has, a stage that found none began at a
// scale where the fits keep proposing the same failed step (Rosenbrock's
// valley seen through a too-wide model), and sigma halves, as a rejected
// search would without the restart.
// The mean never moves to a worse return (a line search accepts improving
// steps only): a restart or a stage spends evaluations, never the point found.
//
// After the restart the mean also moves to the best sample (since format
// version 12): a search that ends with a return told above the mean's, at a
// sample of a batch or a candidate the search passed over, moves the mean
// to that sample's theta. The returns are exact, so the mean's return
// rises; and a wide stage's samples, where the objective is rough at the
// scale of sigma, find better returns than the fitted model's step (the
// deterministic quadrotor, docs/beyond-the-paper.md, "The mean moved to the
// best sample"). Before the restart the local Newton search keeps its
// steps: moving there too changed the smooth rows both ways (the same doc).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "core/sigma_adaptation.hpp"

namespace libnpgpe {

struct StallRestart {
    // Completed iterations without a new best return that make a run at
    // sigma's lower bound stalled.
    static constexpr std::size_t stale_iterations = 5;
    // Completed iterations, and as many without a new best, that end a stage.
    static constexpr std::size_t stage_iterations = 20;
    // The next stage's sigma over the last one's, after a stage that found a new best.
    static constexpr double widening = 4.0;
    // The stages from sigma0 to the widest, each widening times the last
    // (1, 4, 16, 64, then 100 sigma0: 5), and the iterations without a new
    // best that a pass through them takes at least (100): the patience of
    // NPGPE_STOP_NO_PROGRESS that leaves the restarted search its stages.
    static constexpr std::size_t stages_to_widest()
    {
        std::size_t n = 1;
        for (double level = 1.0; level < SigmaAdaptation::shape_hi; level *= widening)
            ++n;
        return n;
    }
    static constexpr std::size_t patience() { return stage_iterations * stages_to_widest(); }

    bool enabled = true;    // false in handles loaded from checkpoints of version 1 to 8
    bool restarted = false; // sigma has restarted at sigma0 in this run
    bool stages = true;     // false in handles loaded from checkpoints of version 1 to 10
    bool to_best = true;    // false in handles loaded from checkpoints of version 1 to 11
    std::size_t since = 0;  // completed iterations since the restart or the last stage began
    double best = -std::numeric_limits<double>::infinity(); // the best return when it began
    double level = 1.0;     // the sigma the last stage began at, in units of sigma0

    // Whether a rejected search, with sigma, sigma0, the absolute lower
    // bound abs_lo and `stale` iterations since the best return improved,
    // restarts sigma (at its lower bound to rounding in every coordinate).
    bool due(const Eigen::VectorXd &sigma, const Eigen::VectorXd &sigma0, double abs_lo,
             std::size_t stale) const noexcept
    {
        if (!enabled || restarted || stale < stale_iterations)
            return false;
        for (Eigen::Index i = 0; i < sigma.size(); ++i)
            if (sigma[i] > SigmaAdaptation::lowest(sigma0[i], abs_lo) * (1.0 + 1e-9))
                return false;
        return true;
    }

    // The restart, with the best return told so far: sigma = sigma0.
    void restart(double best_return, const Eigen::VectorXd &sigma0, Eigen::VectorXd &sigma) noexcept
    {
        restarted = true;
        begin_stage(best_return, 1.0);
        sigma = sigma0;
    }

    // A completed iteration: counts towards the stage under way.
    void completed() noexcept { ++since; }

    // At a rejected search after the restart, with `stale` iterations since
    // the best return improved to best_return: whether the stage ends, and
    // if it does, the next stage's sigma written (widened once a stage has
    // found a new best, else halved, within the lower bound of sigma0 and
    // abs_lo and the upper bound of shape_hi sigma0 and abs_hi).
    bool stage_ends(std::size_t stale, double best_return, const Eigen::VectorXd &sigma0, double abs_lo,
                    double abs_hi, Eigen::VectorXd &sigma) noexcept
    {
        if (!stages || !restarted || since < stage_iterations || stale < stage_iterations)
            return false;
        if (best_return > best || level > 1.0) { // level > 1: an earlier stage found one
            begin_stage(best_return, std::min(widening * level, SigmaAdaptation::shape_hi));
            for (Eigen::Index i = 0; i < sigma.size(); ++i)
                sigma[i] = std::max(sigma0[i], std::min(level * sigma0[i], abs_hi));
        } else {
            begin_stage(best_return, level);
            for (Eigen::Index i = 0; i < sigma.size(); ++i)
                sigma[i] = std::max(0.5 * sigma[i], SigmaAdaptation::lowest(sigma0[i], abs_lo));
        }
        return true;
    }

    // At the end of a search after the restart, with the best return told and
    // the mean's return f0 (if the search knows it): whether the mean moves
    // to the best sample.
    bool moves_to_best(double best_return, bool f0_known, double f0) const noexcept
    {
        return to_best && restarted && f0_known && best_return > f0;
    }

    template <class Io>
    void fields(Io &io)
    {
        io.flag("enabled", enabled);
        io.flag("restarted", restarted);
    }
    // Version 11: the stages of the restarted search.
    template <class Io>
    void stage_fields(Io &io)
    {
        io.flag("stages", stages);
        io.count("since", since);
        io.f64("best", best);
        io.f64("level", level);
    }
    // Version 12: the mean moved to the best sample.
    template <class Io>
    void best_fields(Io &io)
    {
        io.flag("to_best", to_best);
    }
    // After a load: nullptr if the stage is one the engine can be in.
    const char *check() const noexcept
    {
        return level >= 1.0 && level <= SigmaAdaptation::shape_hi && !std::isnan(best)
                   ? nullptr
                   : "stall restart's stage out of range";
    }

private:
    void begin_stage(double best_return, double at) noexcept
    {
        since = 0;
        best = best_return;
        level = at;
    }
};

} // namespace libnpgpe
