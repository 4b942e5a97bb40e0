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
// restart is still reached at its precision. The mean never moves to a
// worse return (a line search accepts improving steps only): the restart
// spends evaluations, never the point found.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "core/sigma_adaptation.hpp"

namespace libnpgpe {

struct StallRestart {
    // Completed iterations without a new best return that make a run at
    // sigma's lower bound stalled.
    static constexpr std::size_t stale_iterations = 5;

    bool enabled = true;    // false in handles loaded from checkpoints of version 1 to 8
    bool restarted = false; // sigma has restarted at sigma0 in this run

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

    template <class Io>
    void fields(Io &io)
    {
        io.flag("enabled", enabled);
        io.flag("restarted", restarted);
    }
};

} // namespace libnpgpe
