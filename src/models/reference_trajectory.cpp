#include "models/reference_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe::models {

namespace {

// 10u^3 - 15u^4 + 6u^5: 0 -> 1 with zero first and second derivatives at both ends.
double smoothstep5(double u) noexcept
{
    u = std::clamp(u, 0.0, 1.0);
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

constexpr std::size_t default_points = 801;
constexpr double default_spacing = 0.05;

// The waypoint path: its moves, their spacing and duration, and the diamond's half-diagonal.
constexpr int waypoint_moves = 10;
constexpr double waypoint_start = 5.0, waypoint_every = 3.5, waypoint_move = 0.75;
constexpr double waypoint_size = 0.175;

// Waypoint k of the path (0 and waypoint_moves: the origin), in units of waypoint_size.
void waypoint(int k, double *xy) noexcept
{
    static const double vx[4] = {1.0, 0.0, -1.0, 0.0}, vy[4] = {0.0, 1.0, 0.0, -1.0};
    if (k <= 0 || k >= waypoint_moves) {
        xy[0] = xy[1] = 0.0;
        return;
    }
    xy[0] = vx[(k - 1) % 4];
    xy[1] = vy[(k - 1) % 4];
}

} // namespace

void waypoint_reference_position(double t, double *xyz) noexcept
{
    xyz[0] = xyz[1] = 0.0;
    xyz[2] = smoothstep5(t / 5.0);
    if (t < waypoint_start)
        return;
    const int k = std::min(int((t - waypoint_start) / waypoint_every), waypoint_moves - 1);
    const double w = smoothstep5((t - waypoint_start - k * waypoint_every) / waypoint_move);
    double from[2], to[2];
    waypoint(k, from);
    waypoint(k + 1, to);
    for (int c = 0; c < 2; ++c)
        xyz[c] = waypoint_size * (from[c] + w * (to[c] - from[c]));
}

void figure_eight_reference_position(double t, double *xyz) noexcept
{
    if (t < 5.0) {
        xyz[0] = 0.0;
        xyz[1] = 0.0;
        xyz[2] = smoothstep5(t / 5.0);
        return;
    }
    const double s = smoothstep5((t - 5.0) / 30.0);
    const double a = 4.0 * M_PI * s;
    xyz[0] = 2.0 * std::sin(a);
    xyz[1] = std::sin(2.0 * a);
    xyz[2] = 1.0 + s;
}

ReferenceTrajectory::ReferenceTrajectory(npgpe_quadrotor_reference path)
{
    void (*position)(double, double *) noexcept = path == NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT
                                                      ? figure_eight_reference_position
                                                      : waypoint_reference_position;
    t_.resize(default_points);
    xyz_.resize(3 * default_points);
    for (std::size_t i = 0; i < default_points; ++i) {
        t_[i] = default_spacing * double(i);
        position(t_[i], &xyz_[3 * i]);
    }
    fit();
}

ReferenceTrajectory::ReferenceTrajectory(std::size_t n, const double *t, const double *xyz)
    : t_(t, t + n), xyz_(xyz, xyz + 3 * n)
{
    fit();
}

// Natural spline: second derivatives zero at both ends, the tridiagonal system
// for the interior ones solved by the Thomas algorithm.
void ReferenceTrajectory::fit()
{
    const std::size_t n = t_.size();
    m2_.assign(3 * n, 0.0);
    if (n < 3)
        return;
    std::vector<double> diag(n), rhs(3 * n);
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
        diag[i] = 2.0 * (h0 + h1);
        for (int c = 0; c < 3; ++c)
            rhs[3 * i + c] = 6.0 * ((xyz_[3 * (i + 1) + c] - xyz_[3 * i + c]) / h1 -
                                    (xyz_[3 * i + c] - xyz_[3 * (i - 1) + c]) / h0);
    }
    // Forward elimination: the sub- and super-diagonal of row i are h_{i-1}, h_i.
    for (std::size_t i = 2; i + 1 < n; ++i) {
        const double h = t_[i] - t_[i - 1];
        const double w = h / diag[i - 1];
        diag[i] -= w * h;
        for (int c = 0; c < 3; ++c)
            rhs[3 * i + c] -= w * rhs[3 * (i - 1) + c];
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
        const double h1 = t_[i + 1] - t_[i];
        for (int c = 0; c < 3; ++c)
            m2_[3 * i + c] = (rhs[3 * i + c] - h1 * m2_[3 * (i + 1) + c]) / diag[i];
    }
}

ReferencePoint ReferenceTrajectory::at(double t, std::size_t &cursor) const noexcept
{
    const std::size_t n = t_.size();
    t = std::clamp(t, t_.front(), t_.back());
    std::size_t i = std::min(cursor, n - 2);
    if (t < t_[i] || t > t_[i + 1]) {
        // Binary search for t_[i] <= t <= t_[i+1].
        i = std::size_t(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
        i = std::clamp<std::size_t>(i, 1, n - 1) - 1;
    }
    cursor = i;
    const double h = t_[i + 1] - t_[i];
    const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
    ReferencePoint ref;
    for (int c = 0; c < 3; ++c) {
        const double y0 = xyz_[3 * i + c], y1 = xyz_[3 * (i + 1) + c];
        const double m0 = m2_[3 * i + c], m1 = m2_[3 * (i + 1) + c];
        ref.pos[c] = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        ref.vel[c] = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
    }
    return ref;
}

} // namespace libnpgpe::models
