// The rotor terms of Eq. (3) formed once per hold interval change no bit of
// the right-hand side: quadrotor_derivative equals, to the last bit, Eq. (3)
// evaluated here in one piece with every rotor term formed at each call (the
// form the flight used before), for random states, rotor speeds and
// parameters. The stepper is deterministic, so the flights and their returns
// are bit-for-bit those of that form too.
#include <cmath>
#include <cstring>
#include <random>

#include "models/quadrotor_dynamics.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using namespace libnpgpe::models;

namespace {

void equation_3(const QuadrotorParameters &par, const double *s, const double *omega, double *ds)
{
    const double w1 = omega[0], w2 = omega[1], w3 = omega[2], w4 = omega[3];
    const double w1s = w1 * w1, w2s = w2 * w2, w3s = w3 * w3, w4s = w4 * w4;
    const double omega_r = -w1 + w2 - w3 + w4;
    const double thrust = par.thrust_coeff * (w1s + w2s + w3s + w4s);
    const double sphi = std::sin(s[PHI]), cphi = std::cos(s[PHI]);
    const double sth = std::sin(s[THETA]), cth = std::cos(s[THETA]);
    const double spsi = std::sin(s[PSI]), cpsi = std::cos(s[PSI]);
    const double p = s[P], q = s[Q], r = s[R];
    const double a = thrust / par.mass;
    ds[X] = s[VX];
    ds[Y] = s[VY];
    ds[Z] = s[VZ];
    ds[VX] = a * (cpsi * cphi * sth + sphi * spsi);
    ds[VY] = a * (spsi * cphi * sth - sphi * cpsi);
    ds[VZ] = a * (cth * cphi) - par.gravity;
    const double ix = par.inertia_x, iy = par.inertia_y, iz = par.inertia_z;
    const double bl = par.thrust_coeff * par.arm_length;
    ds[P] = (iy - iz) / ix * q * r + bl / ix * (w4s - w2s) - par.rotor_inertia / ix * q * omega_r;
    ds[Q] = (iz - ix) / iy * p * r + bl / iy * (w3s - w1s) - par.rotor_inertia / iy * p * omega_r;
    ds[R] = (ix - iy) / iz * p * q + par.drag_coeff / iz * (-w1s + w2s - w3s + w4s);
    const double tth = sth / cth;
    ds[PHI] = p + q * sphi * tth + r * cphi * tth;
    ds[THETA] = q * cphi - r * sphi;
    ds[PSI] = (q * sphi + r * cphi) / cth;
}

} // namespace

static void test_held_rotor_terms_give_equation_3_bit_for_bit(void **)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0), speed(0.0, 400.0), factor(0.5, 2.0);
    const QuadrotorParameters os4;
    for (int rep = 0; rep < 20000; ++rep) {
        QuadrotorParameters par = os4;
        if (rep % 2) { // other airframes too
            par.mass *= factor(rng);
            par.inertia_x *= factor(rng);
            par.inertia_y *= factor(rng);
            par.inertia_z *= factor(rng);
            par.arm_length *= factor(rng);
            par.thrust_coeff *= factor(rng);
            par.drag_coeff *= factor(rng);
            par.rotor_inertia *= factor(rng);
        }
        double s[STATE_DIM], omega[4], want[STATE_DIM], got[STATE_DIM], again[STATE_DIM];
        for (int i = 0; i < STATE_DIM; ++i)
            s[i] = 10.0 * u(rng);
        s[PHI] = 1.4 * u(rng);
        s[THETA] = 1.4 * u(rng);
        s[PSI] = 4.0 * u(rng);
        for (double &w : omega)
            w = speed(rng);
        equation_3(par, s, omega, want);
        quadrotor_derivative(s, rotor_terms(par, omega), got);
        quadrotor_derivative(par, s, omega, again);
        assert_memory_equal(got, want, sizeof want);
        assert_memory_equal(again, want, sizeof want);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_held_rotor_terms_give_equation_3_bit_for_bit),
)
