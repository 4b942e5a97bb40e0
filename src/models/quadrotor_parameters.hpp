// Physical parameters of the quadrotor of Eq. (3); defaults are the OS4
// (Bouabdallah's quadrotor, as used throughout the literature).
#pragma once

#include <cmath>

namespace libnpgpe::models {

struct QuadrotorParameters {
    double mass = 0.65;          // m, kg
    double inertia_x = 7.5e-3;   // I_x, kg m^2
    double inertia_y = 7.5e-3;   // I_y, kg m^2
    double inertia_z = 1.3e-2;   // I_z, kg m^2
    double arm_length = 0.23;    // l, m
    double thrust_coeff = 3.13e-5; // b, N s^2
    double drag_coeff = 7.5e-7;  // d, N m s^2
    double rotor_inertia = 6e-5; // J_m, kg m^2
    double gravity = 9.81;       // g, m/s^2
    double omega_max = 400.0;    // rotor speed saturation, rad/s

    // Omega_h = sqrt(m g / (4 b)), the rotor speed that holds the weight.
    double hover_speed() const { return std::sqrt(mass * gravity / (4.0 * thrust_coeff)); }
};

} // namespace libnpgpe::models
