// The hierarchical controller of Section V-B: a position loop producing thrust
// and attitude set points, an attitude loop producing torques, mixed into
// rotor speeds. Six PD regulators; their gains are the policy parameters
// rho = [k_x, k_y, k_z, k_phi, k_theta, k_psi].
#pragma once

#include "models/quadrotor_parameters.hpp"

namespace libnpgpe::models {

// The policy parameters: one gain per regulator.
constexpr int GAIN_COUNT = 6;

// Each regulator is k (e + T_d edot): the gain k is the policy parameter, the
// derivative time T_d is fixed here (the loop's shape, not tuned by the policy).
struct ControllerShape {
    double td_xy = 0.5;        // s, position x and y
    double td_z = 0.2;         // s, altitude
    double td_tilt = 0.2;      // s, roll and pitch
    double td_yaw = 0.2;       // s, yaw
    double tilt_limit = 0.5;   // rad, smooth bound on the roll and pitch set points
    double min_cos_tilt = 0.5; // floor of cos(phi) cos(theta) in the thrust compensation
};

struct ReferencePoint {
    double pos[3];
    double vel[3];
};

// Rotor speeds (rad/s, saturated to [0, omega_max]) for the state, the
// reference point and the gains.
void cascaded_pd_control(const QuadrotorParameters &par, const ControllerShape &shape,
                         const double *gains, const double *state, const ReferencePoint &ref,
                         double *omega) noexcept;

} // namespace libnpgpe::models
