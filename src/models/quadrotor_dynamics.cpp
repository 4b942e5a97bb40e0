#include "models/quadrotor_dynamics.hpp"

#include <cmath>

namespace libnpgpe::models {

RotorTerms rotor_terms(const QuadrotorParameters &par, const double *omega) noexcept
{
    const double w1 = omega[0], w2 = omega[1], w3 = omega[2], w4 = omega[3];
    const double w1s = w1 * w1, w2s = w2 * w2, w3s = w3 * w3, w4s = w4 * w4;
    const double ix = par.inertia_x, iy = par.inertia_y, iz = par.inertia_z;
    const double bl = par.thrust_coeff * par.arm_length;
    RotorTerms t;
    t.accel = par.thrust_coeff * (w1s + w2s + w3s + w4s) / par.mass;
    t.omega_r = -w1 + w2 - w3 + w4;
    t.torque_p = bl / ix * (w4s - w2s);
    t.torque_q = bl / iy * (w3s - w1s);
    t.torque_r = par.drag_coeff / iz * (-w1s + w2s - w3s + w4s);
    t.coupling_p = (iy - iz) / ix;
    t.coupling_q = (iz - ix) / iy;
    t.coupling_r = (ix - iy) / iz;
    t.gyro_p = par.rotor_inertia / ix;
    t.gyro_q = par.rotor_inertia / iy;
    t.gravity = par.gravity;
    return t;
}

void quadrotor_derivative(const double *s, const RotorTerms &t, double *ds) noexcept
{
    const double sphi = std::sin(s[PHI]), cphi = std::cos(s[PHI]);
    const double sth = std::sin(s[THETA]), cth = std::cos(s[THETA]);
    const double spsi = std::sin(s[PSI]), cpsi = std::cos(s[PSI]);
    const double p = s[P], q = s[Q], r = s[R];
    const double a = t.accel;

    ds[X] = s[VX];
    ds[Y] = s[VY];
    ds[Z] = s[VZ];
    // Thrust along body z rotated by the ZYX Euler angles.
    ds[VX] = a * (cpsi * cphi * sth + sphi * spsi);
    ds[VY] = a * (spsi * cphi * sth - sphi * cpsi);
    ds[VZ] = a * (cth * cphi) - t.gravity;

    // Gyroscopic signs as printed in Eq. (3).
    ds[P] = t.coupling_p * q * r + t.torque_p - t.gyro_p * q * t.omega_r;
    ds[Q] = t.coupling_q * p * r + t.torque_q - t.gyro_q * p * t.omega_r;
    ds[R] = t.coupling_r * p * q + t.torque_r;

    // ZYX Euler-angle kinematics (the paper's thetadot line corrected to cos(phi), sin(phi)).
    const double tth = sth / cth;
    ds[PHI] = p + q * sphi * tth + r * cphi * tth;
    ds[THETA] = q * cphi - r * sphi;
    ds[PSI] = (q * sphi + r * cphi) / cth;
}

void quadrotor_derivative(const QuadrotorParameters &par, const double *s, const double *omega,
                          double *ds) noexcept
{
    quadrotor_derivative(s, rotor_terms(par, omega), ds);
}

} // namespace libnpgpe::models
