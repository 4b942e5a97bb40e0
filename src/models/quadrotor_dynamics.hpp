// Eq. (3) of the paper: the rigid-body dynamics of the quadrotor.
#pragma once

#include <cmath>

#include "models/quadrotor_parameters.hpp"

namespace libnpgpe::models {

// State indices, in the order of the public header.
enum StateIndex {
    X = 0, Y, Z, VX, VY, VZ, PHI, THETA, PSI, P, Q, R, STATE_DIM
};

constexpr int ROTOR_COUNT = 4;

// |theta| at which the ZYX Euler kinematics of Eq. (3) are singular (1 / cos theta).
constexpr double euler_singularity = M_PI / 2;

// The terms of Eq. (3) fixed by the parameters and the rotor speeds alone,
// formed once per hold interval instead of at every stage of the stepper.
struct RotorTerms {
    double accel;                  // thrust / mass
    double omega_r;                // residual rotor speed of the gyroscopic terms
    double torque_p, torque_q, torque_r; // rotor torques over the inertias
    double coupling_p, coupling_q, coupling_r; // (I_y - I_z) / I_x and its cyclic shifts
    double gyro_p, gyro_q;         // J_m / I_x, J_m / I_y
    double gravity;
};

// omega: the four rotor speeds (rad/s) as given, without saturation.
RotorTerms rotor_terms(const QuadrotorParameters &par, const double *omega) noexcept;

// dstate = f(state, omega) for the rotor terms of omega. |theta| must stay
// below euler_singularity; the caller guards it.
void quadrotor_derivative(const double *state, const RotorTerms &rotor, double *dstate) noexcept;

// The same from the rotor speeds.
void quadrotor_derivative(const QuadrotorParameters &par, const double *state, const double *omega,
                          double *dstate) noexcept;

} // namespace libnpgpe::models
