#include "models/quadrotor_dynamics.hpp"

#include <cmath>

namespace libnpgpe::models {

void quadrotor_derivative(const QuadrotorParameters &par, const double *s, const double *omega,
                          double *ds) noexcept
{
    const double w1 = omega[0], w2 = omega[1], w3 = omega[2], w4 = omega[3];
    const double w1s = w1 * w1, w2s = w2 * w2, w3s = w3 * w3, w4s = w4 * w4;
    const double omega_r = -w1 + w2 - w3 + w4; // residual rotor speed of the gyroscopic terms
    const double thrust = par.thrust_coeff * (w1s + w2s + w3s + w4s);

    const double sphi = std::sin(s[PHI]), cphi = std::cos(s[PHI]);
    const double sth = std::sin(s[THETA]), cth = std::cos(s[THETA]);
    const double spsi = std::sin(s[PSI]), cpsi = std::cos(s[PSI]);
    const double p = s[P], q = s[Q], r = s[R];
    const double a = thrust / par.mass;

    ds[X] = s[VX];
    ds[Y] = s[VY];
    ds[Z] = s[VZ];
    // Thrust along body z rotated by the ZYX Euler angles.
    ds[VX] = a * (cpsi * cphi * sth + sphi * spsi);
    ds[VY] = a * (spsi * cphi * sth - sphi * cpsi);
    ds[VZ] = a * (cth * cphi) - par.gravity;

    const double ix = par.inertia_x, iy = par.inertia_y, iz = par.inertia_z;
    const double bl = par.thrust_coeff * par.arm_length;
    // Gyroscopic signs as printed in Eq. (3).
    ds[P] = (iy - iz) / ix * q * r + bl / ix * (w4s - w2s) - par.rotor_inertia / ix * q * omega_r;
    ds[Q] = (iz - ix) / iy * p * r + bl / iy * (w3s - w1s) - par.rotor_inertia / iy * p * omega_r;
    ds[R] = (ix - iy) / iz * p * q + par.drag_coeff / iz * (-w1s + w2s - w3s + w4s);

    // ZYX Euler-angle kinematics (the paper's thetadot line corrected to cos(phi), sin(phi)).
    const double tth = sth / cth;
    ds[PHI] = p + q * sphi * tth + r * cphi * tth;
    ds[THETA] = q * cphi - r * sphi;
    ds[PSI] = (q * sphi + r * cphi) / cth;
}

} // namespace libnpgpe::models
