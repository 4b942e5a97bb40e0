// Eq. (3) of the paper: the rigid-body dynamics of the quadrotor.
#pragma once

#include "models/quadrotor_parameters.hpp"

namespace libnpgpe::models {

// State indices, in the order of the public header.
enum StateIndex {
    X = 0, Y, Z, VX, VY, VZ, PHI, THETA, PSI, P, Q, R, STATE_DIM
};

// dstate = f(state, omega) with omega the four rotor speeds (rad/s) as given,
// without saturation. |theta| must stay below pi/2 (the Euler kinematics are
// singular there); the caller guards it.
void quadrotor_derivative(const QuadrotorParameters &par, const double *state, const double *omega,
                          double *dstate) noexcept;

} // namespace libnpgpe::models
