#include "models/cascaded_pd_controller.hpp"

#include <algorithm>
#include <cmath>

#include "models/quadrotor_dynamics.hpp"

namespace libnpgpe::models {

namespace {

// Bounded set point with unit slope at zero, so small errors see the bare gain.
double soft_limit(double v, double limit) noexcept { return limit * std::tanh(v / limit); }

double wrap_angle(double a) noexcept { return std::remainder(a, 2.0 * M_PI); }

} // namespace

void cascaded_pd_control(const QuadrotorParameters &par, const ControllerShape &shape,
                         const double *k, const double *s, const ReferencePoint &ref,
                         double *omega) noexcept
{
    const double sphi = std::sin(s[PHI]), cphi = std::cos(s[PHI]);
    const double sth = std::sin(s[THETA]), cth = std::cos(s[THETA]);
    const double spsi = std::sin(s[PSI]), cpsi = std::cos(s[PSI]);

    // Position loop, x and y errors seen in the heading frame (yawed by psi).
    const double ex = ref.pos[0] - s[X], ey = ref.pos[1] - s[Y], ez = ref.pos[2] - s[Z];
    const double dex = ref.vel[0] - s[VX], dey = ref.vel[1] - s[VY], dez = ref.vel[2] - s[VZ];
    const double ehx = cpsi * ex + spsi * ey, ehy = -spsi * ex + cpsi * ey;
    const double dehx = cpsi * dex + spsi * dey, dehy = -spsi * dex + cpsi * dey;
    // Positive pitch accelerates toward +x, positive roll toward -y: k_y < 0 is the stable sign.
    const double theta_set = soft_limit(k[0] * (ehx + shape.td_xy * dehx), shape.tilt_limit);
    const double phi_set = soft_limit(k[1] * (ehy + shape.td_xy * dehy), shape.tilt_limit);
    const double tilt = std::max(cphi * cth, shape.min_cos_tilt);
    const double thrust =
        std::max(0.0, (par.mass * par.gravity + k[2] * (ez + shape.td_z * dez)) / tilt);

    // Attitude loop on the Euler angles, derivative on the measured Euler rates.
    const double p = s[P], q = s[Q], r = s[R];
    const double phidot = p + (q * sphi + r * cphi) * sth / cth;
    const double thetadot = q * cphi - r * sphi;
    const double psidot = (q * sphi + r * cphi) / cth;
    const double tau_phi = k[3] * (phi_set - s[PHI] - shape.td_tilt * phidot);
    const double tau_theta = k[4] * (theta_set - s[THETA] - shape.td_tilt * thetadot);
    const double tau_psi = k[5] * (wrap_angle(-s[PSI]) - shape.td_yaw * psidot);

    // Mixer: the inverse of U = b sum W_i, tau_phi = b l (W4 - W2),
    // tau_theta = b l (W3 - W1), tau_psi = d (-W1 + W2 - W3 + W4), W_i = Omega_i^2.
    const double base = thrust / (4.0 * par.thrust_coeff);
    const double roll = tau_phi / (2.0 * par.thrust_coeff * par.arm_length);
    const double pitch = tau_theta / (2.0 * par.thrust_coeff * par.arm_length);
    const double yaw = tau_psi / (4.0 * par.drag_coeff);
    const double w[4] = {base - pitch - yaw, base - roll + yaw, base + pitch - yaw,
                         base + roll + yaw};
    const double wmax = par.omega_max * par.omega_max;
    for (int i = 0; i < 4; ++i)
        omega[i] = std::sqrt(std::clamp(w[i], 0.0, wmax));
}

} // namespace libnpgpe::models
