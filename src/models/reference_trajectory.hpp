// The reference position xi_ref(t): sampled points joined by a natural cubic
// spline per coordinate, and the built-in paths (waypoints, figure-eight).
#pragma once

#include <cstddef>
#include <vector>

#include "npgpe.h"
#include "models/cascaded_pd_controller.hpp"

namespace libnpgpe::models {

class ReferenceTrajectory {
public:
    // A built-in path (a known value, checked by the caller): 801 samples at
    // 0.05 s of its position function below.
    explicit ReferenceTrajectory(npgpe_quadrotor_reference path = NPGPE_QUADROTOR_REFERENCE_WAYPOINTS);
    // Points t (n, t[0] = 0, increasing) and xyz (3n, row-major), already validated.
    ReferenceTrajectory(std::size_t n, const double *t, const double *xyz);

    std::size_t size() const { return t_.size(); }
    double duration() const { return t_.back(); }
    const std::vector<double> &times() const { return t_; }
    const std::vector<double> &points() const { return xyz_; }

    // Position and velocity at time t, clamped to [0, duration]. `cursor`
    // remembers the last interval so a flight's increasing times cost O(1).
    ReferencePoint at(double t, std::size_t &cursor) const noexcept;

private:
    void fit();

    std::vector<double> t_;
    std::vector<double> xyz_;  // n x 3
    std::vector<double> m2_;   // n x 3 second derivatives of the spline
};

// The default path, calibrated for Table II (docs/table2.md), in m at time t (s):
//  0-5 s   take-off from the origin to (0, 0, 1), quintic smoothstep;
//  5-40 s  ten moves between waypoints at 1 m altitude, one every 3.5 s from
//          5 s, each a 0.75 s quintic smoothstep: from the origin to (a, 0),
//          twice round the diamond (a, 0) -> (0, a) -> (-a, 0) -> (0, -a) ->
//          (a, 0), and back to the origin (at 37.25 s), a = 0.175 m.
void waypoint_reference_position(double t, double *xyz) noexcept;

// The figure-eight path (the default before the calibration):
//  0-5 s   take-off from the origin to (0, 0, 1), quintic smoothstep;
//  5-35 s  two figure-eights x = 2 sin a, y = sin 2a, a = 4 pi s(t), climbing
//          z = 1 + s(t) with s the quintic smoothstep of (t - 5)/30;
//  35-40 s hold at (0, 0, 2).
// Every joint has zero velocity and acceleration.
void figure_eight_reference_position(double t, double *xyz) noexcept;

} // namespace libnpgpe::models
