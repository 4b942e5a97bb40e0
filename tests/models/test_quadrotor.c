/* The quadrotor model against physics (hover equilibrium, free fall, the
 * torque signs of Eq. (3)), a tighter integration, and the documented flight
 * envelope of rho0. Truths are computed here from the OS4 parameters. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include "npgpe.h"

/* The OS4 quadrotor's published parameters (Bouabdallah and Siegwart,
 * "Backstepping and sliding-mode techniques applied to an indoor micro
 * quadrotor", ICRA 2005), which the model takes as its defaults. */
#define M_OS4 0.65
#define IX 7.5e-3
#define IY 7.5e-3
#define IZ 1.3e-2
#define L_ARM 0.23
#define B_THRUST 3.13e-5
#define D_DRAG 7.5e-7
#define J_ROTOR 6e-5
#define G 9.81

static const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};

static double hover_speed(void) { return sqrt(M_OS4 * G / (4.0 * B_THRUST)); }

static npgpe_quadrotor *make(npgpe_distance d)
{
    npgpe_quadrotor *q = NULL;
    assert_int_equal(npgpe_quadrotor_create(&q, d), NPGPE_OK);
    assert_non_null(q);
    return q;
}

static void defaults_are_os4(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const struct { npgpe_quadrotor_parameter p; double v; } expect[] = {
        {NPGPE_QUADROTOR_MASS, M_OS4},          {NPGPE_QUADROTOR_INERTIA_X, IX},
        {NPGPE_QUADROTOR_INERTIA_Y, IY},        {NPGPE_QUADROTOR_INERTIA_Z, IZ},
        {NPGPE_QUADROTOR_ARM_LENGTH, L_ARM},    {NPGPE_QUADROTOR_THRUST_COEFF, B_THRUST},
        {NPGPE_QUADROTOR_DRAG_COEFF, D_DRAG},   {NPGPE_QUADROTOR_ROTOR_INERTIA, J_ROTOR},
        {NPGPE_QUADROTOR_GRAVITY, G},           {NPGPE_QUADROTOR_CONTROL_PERIOD, 0.01},
        {NPGPE_QUADROTOR_DISCOUNT, 1.0},
    };
    for (size_t i = 0; i < sizeof expect / sizeof *expect; ++i) {
        double v = -1.0;
        assert_int_equal(npgpe_quadrotor_get_parameter(q, expect[i].p, &v), NPGPE_OK);
        assert_true(v == expect[i].v);
    }
    assert_true(fabs(hover_speed() - 225.7) < 0.05);
    npgpe_quadrotor_destroy(q);
}

/* ---- the dynamics ---- */

static void hover_at_rest_stays_at_rest(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double wh = hover_speed();
    const double omega[4] = {wh, wh, wh, wh};
    double s[12] = {1.0, -2.0, 3.0, 0, 0, 0, 0, 0, 0.7, 0, 0, 0}; /* any position and yaw */
    double ds[12];
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_OK);
    for (int i = 0; i < 12; ++i)
        assert_true(fabs(ds[i]) < 1e-12);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 20.0), NPGPE_OK);
    assert_true(fabs(s[0] - 1.0) < 1e-9 && fabs(s[1] + 2.0) < 1e-9 && fabs(s[2] - 3.0) < 1e-9);
    for (int i = 3; i < 12; ++i)
        assert_true(fabs(s[i] - (i == 8 ? 0.7 : 0.0)) < 1e-9);
    npgpe_quadrotor_destroy(q);
}

/* Zero thrust: z = z0 + vz0 t - g t^2 / 2, horizontal motion uniform. */
static void zero_thrust_is_free_fall(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double omega[4] = {0, 0, 0, 0};
    double s[12] = {0.5, 0.0, 100.0, 0.3, -0.2, 4.0, 0.1, -0.2, 0.3, 0, 0, 0};
    const double t = 3.0;
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, t), NPGPE_OK);
    const double z = 100.0 + 4.0 * t - 0.5 * G * t * t;
    /* abs and rel tolerance 1e-9 per step: the error stays far below 1e-7 m. */
    assert_true(fabs(s[2] - z) < 1e-7);
    assert_true(fabs(s[5] - (4.0 - G * t)) < 1e-7);
    assert_true(fabs(s[0] - (0.5 + 0.3 * t)) < 1e-7);
    assert_true(fabs(s[1] - (-0.2 * t)) < 1e-7);
    assert_true(fabs(s[6] - 0.1) < 1e-12 && fabs(s[7] + 0.2) < 1e-12 && fabs(s[8] - 0.3) < 1e-12);
    npgpe_quadrotor_destroy(q);
}

/* Rotor `up` 5 rad/s above hover and rotor `down` below it with the sum of
 * squares kept (no yaw torque, same thrust), from rest at 1 m: the derivative
 * in ds, and the rate b l (W_up^2 - W_down^2) / inertia that Eq. (3) gives the
 * axis, which must be positive and be ds[axis]. */
static double differential_torque(npgpe_quadrotor *q, int up, int down, double inertia, int axis,
                                  double s[12], double omega[4], double ds[12])
{
    const double wh = hover_speed();
    const double w_up = wh + 5.0, w_down = sqrt(2 * wh * wh - w_up * w_up);
    for (int i = 0; i < 4; ++i)
        omega[i] = i == up ? w_up : i == down ? w_down : wh;
    memset(s, 0, 12 * sizeof *s);
    s[2] = 1.0;
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_OK);
    const double rate = B_THRUST * L_ARM / inertia * (w_up * w_up - w_down * w_down);
    assert_true(rate > 0.0);
    assert_true(fabs(ds[axis] - rate) < 1e-12 * rate);
    return rate;
}

/* Omega_4 > Omega_2: pdot = b l (W4^2 - W2^2) / I_x > 0, the quadrotor rolls
 * positive and then accelerates toward -y. */
static void roll_torque_from_rotor_4_over_rotor_2(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    double s[12], omega[4], ds[12];
    const double pdot = differential_torque(q, 3, 1, IX, 9, s, omega, ds);
    assert_true(fabs(ds[10]) < 1e-12 && fabs(ds[11]) < 1e-12);
    assert_true(fabs(ds[5]) < 1e-12); /* thrust still equals the weight */
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 0.2), NPGPE_OK);
    assert_true(s[9] > 0.0 && s[6] > 0.0);
    /* phi = pdot t^2 / 2 while the angle is small (and q = r = 0 exactly) */
    assert_true(fabs(s[6] - 0.5 * pdot * 0.04) < 1e-9);
    assert_true(s[4] < 0.0 && s[1] < 0.0); /* toward -y */
    npgpe_quadrotor_destroy(q);
}

/* Omega_3 > Omega_1: qdot = b l (W3^2 - W1^2) / I_y > 0, positive pitch, then +x. */
static void pitch_torque_from_rotor_3_over_rotor_1(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    double s[12], omega[4], ds[12];
    differential_torque(q, 2, 0, IY, 10, s, omega, ds);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 0.2), NPGPE_OK);
    assert_true(s[7] > 0.0 && s[3] > 0.0 && s[0] > 0.0);
    npgpe_quadrotor_destroy(q);
}

/* Rotors 2 and 4 faster than 1 and 3 with the same total thrust: only the
 * drag term acts, rdot = d (-W1^2 + W2^2 - W3^2 + W4^2) / I_z > 0. */
static void yaw_from_the_drag_term(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double wh = hover_speed();
    const double fast = wh + 10.0, slow = sqrt(2 * wh * wh - fast * fast);
    const double omega[4] = {slow, fast, slow, fast};
    double s[12] = {0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, ds[12];
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_OK);
    const double rdot = D_DRAG / IZ * 2.0 * (fast * fast - slow * slow);
    assert_true(rdot > 0.0);
    assert_true(fabs(ds[11] - rdot) < 1e-12 * rdot);
    assert_true(fabs(ds[9]) < 1e-12 && fabs(ds[10]) < 1e-12 && fabs(ds[5]) < 1e-12);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 1.0), NPGPE_OK);
    assert_true(fabs(s[8] - 0.5 * rdot) < 1e-9); /* psi = rdot t^2 / 2 */
    assert_true(fabs(s[0]) < 1e-12 && fabs(s[1]) < 1e-12 && fabs(s[2] - 1.0) < 1e-9);
    npgpe_quadrotor_destroy(q);
}

/* The remaining terms of Eq. (3) at a generic state, written out here:
 * gyroscopic terms with Omega_R = -W1 + W2 - W3 + W4 and the signs as printed,
 * Coriolis terms, the ZYX translational lines and the corrected kinematics
 * thetadot = q cos(phi) - r sin(phi). */
static void generic_state_matches_equation_3(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double s[12] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.3, -0.25, 1.1, 0.7, -0.4, 0.9};
    const double w[4] = {210.0, 240.0, 230.0, 220.0};
    double ds[12];
    assert_int_equal(npgpe_quadrotor_derivative(q, s, w, ds), NPGPE_OK);
    const double phi = s[6], th = s[7], psi = s[8], p = s[9], qq = s[10], r = s[11];
    const double U = B_THRUST * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
    const double WR = -w[0] + w[1] - w[2] + w[3];
    const double expect[12] = {
        0.4, 0.5, 0.6,
        U * (cos(psi) * cos(phi) * sin(th) + sin(phi) * sin(psi)) / M_OS4,
        U * (sin(psi) * cos(phi) * sin(th) - sin(phi) * cos(psi)) / M_OS4,
        U * cos(th) * cos(phi) / M_OS4 - G,
        p + qq * sin(phi) * tan(th) + r * cos(phi) * tan(th),
        qq * cos(phi) - r * sin(phi),
        qq * sin(phi) / cos(th) + r * cos(phi) / cos(th),
        (IY - IZ) / IX * qq * r + B_THRUST * L_ARM / IX * (w[3] * w[3] - w[1] * w[1]) - J_ROTOR / IX * qq * WR,
        (IZ - IX) / IY * p * r + B_THRUST * L_ARM / IY * (w[2] * w[2] - w[0] * w[0]) - J_ROTOR / IY * p * WR,
        (IX - IY) / IZ * p * qq + D_DRAG / IZ * (-w[0] * w[0] + w[1] * w[1] - w[2] * w[2] + w[3] * w[3]),
    };
    for (int i = 0; i < 12; ++i)
        assert_true(fabs(ds[i] - expect[i]) <= 1e-12 * (1.0 + fabs(expect[i])));
    npgpe_quadrotor_destroy(q);
}

/* ---- the closed loop ---- */

static double fly(npgpe_quadrotor *q, const double gains[6])
{
    double ret = NAN;
    assert_int_equal(npgpe_quadrotor_return(q, gains, &ret), NPGPE_OK);
    assert_true(isfinite(ret));
    return ret;
}

static void integrator_error_against_100x_tighter_tolerance(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    size_t rows = 0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), NPGPE_OK);
    double *a = malloc(rows * 16 * sizeof *a), *b = malloc(rows * 16 * sizeof *b);
    double ra, rb;
    size_t na, nb;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, a, rows, &na, &ra), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_set_parameter(q, NPGPE_QUADROTOR_ABS_TOLERANCE, 1e-11), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_set_parameter(q, NPGPE_QUADROTOR_REL_TOLERANCE, 1e-11), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, b, rows, &nb, &rb), NPGPE_OK);
    assert_int_equal(na, rows);
    assert_int_equal(nb, rows);
    double worst = 0.0;
    for (size_t i = 0; i < rows * 16; ++i)
        worst = fmax(worst, fabs(a[i] - b[i]));
    assert_true(worst < 1e-7);                    /* any state, over the 40 s */
    assert_true(fabs(ra - rb) < 1e-8 * fabs(rb)); /* far below what sigma = 0.01 moves */
    free(a);
    free(b);
    npgpe_quadrotor_destroy(q);
}

/* The documented envelope of rho0 on each built-in reference (README): the
 * flight completes, every position coordinate stays within `max_error` of the
 * reference, |phi| and |theta| stay below `max_tilt`, and at 40 s the
 * quadrotor hovers within `hover` of the reference's last point. */
static void check_envelope(npgpe_quadrotor *q, double max_error, double max_tilt, double hover,
                           const double end[3])
{
    assert_int_equal(npgpe_quadrotor_set_distance(q, NPGPE_DISTANCE_L1), NPGPE_OK);
    size_t rows = 0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), NPGPE_OK);
    assert_int_equal(rows, 4001);
    double *buf = malloc(rows * 16 * sizeof *buf), ret, d1 = 0.0, d2 = 0.0;
    size_t n = 0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, buf, rows, &n, &ret), NPGPE_OK);
    assert_int_equal(n, rows);
    npgpe_flight_outcome out;
    double flown;
    assert_int_equal(npgpe_quadrotor_last_flight(q, &out, &flown), NPGPE_OK);
    assert_int_equal(out, NPGPE_FLIGHT_COMPLETED);
    assert_true(fabs(flown - 40.0) < 1e-9);
    for (size_t j = 0; j < rows; ++j) {
        const double *row = buf + 16 * j;
        assert_true(fabs(row[0] - 0.01 * (double)j) < 1e-9);
        for (int c = 0; c < 3; ++c)
            assert_true(fabs(row[1 + c] - row[13 + c]) < max_error);
        assert_true(fabs(row[7]) < max_tilt && fabs(row[8]) < max_tilt);
        if (j > 0) { /* the reward of step j-1, from the dumped columns */
            for (int c = 0; c < 3; ++c) {
                const double e = row[1 + c] - row[13 + c];
                d1 += fabs(e);
                d2 += e * e;
            }
        }
    }
    const double *last = buf + 16 * (rows - 1);
    for (int c = 0; c < 3; ++c) {
        assert_true(fabs(last[13 + c] - end[c]) < 1e-12);
        assert_true(fabs(last[1 + c] - end[c]) < hover);
    }
    /* The return is the sum of the per-step rewards (discount 1). */
    assert_true(fabs(ret + d1) < 1e-9 * d1);
    assert_true(ret < -1.0); /* visibly imperfect */
    assert_int_equal(npgpe_quadrotor_set_distance(q, NPGPE_DISTANCE_L2_SQUARED), NPGPE_OK);
    const double r2 = fly(q, rho0);
    assert_true(fabs(r2 + d2) < 1e-9 * d2);
    assert_true(fabs(fly(q, rho0) - r2) == 0.0); /* deterministic, flight after flight */
    free(buf);
}

static void rho0_flies_the_reference_within_its_envelope(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double origin[3] = {0.0, 0.0, 1.0}, top[3] = {0.0, 0.0, 2.0};
    check_envelope(q, 0.15, 0.3, 0.01, origin); /* the default: waypoints */
    assert_int_equal(npgpe_quadrotor_use_reference(q, NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT),
                     NPGPE_OK);
    check_envelope(q, 0.3, 0.35, 0.02, top);
    npgpe_quadrotor_destroy(q);
}

/* A fixed-seed Gaussian perturbation of rho0 with sigma = 0.01 (the paper's)
 * changes both returns by far more than the integrator error: the landscape
 * is not flat. Somewhat larger position and attitude gains do better:
 * something to optimize. */
static double gauss(uint64_t *s)
{
    /* splitmix64 and Box-Muller, seeded: the same draw on every platform */
    double u[2];
    for (int i = 0; i < 2; ++i) {
        uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        u[i] = ((double)(z >> 11) + 0.5) / 9007199254740992.0;
    }
    return sqrt(-2.0 * log(u[0])) * cos(2.0 * 3.14159265358979323846 * u[1]);
}

static void perturbing_rho0_changes_the_return(void **state)
{
    (void)state;
    const npgpe_distance ds[2] = {NPGPE_DISTANCE_L1, NPGPE_DISTANCE_L2_SQUARED};
    for (int k = 0; k < 2; ++k) {
        npgpe_quadrotor *q = make(ds[k]);
        const double base = fly(q, rho0);
        uint64_t seed = 20150712u;
        for (int trial = 0; trial < 3; ++trial) {
            double g[6];
            for (int i = 0; i < 6; ++i)
                g[i] = rho0[i] + 0.01 * gauss(&seed);
            const double r = fly(q, g);
            assert_true(fabs(r - base) > 1e-5 * fabs(base));
        }
        const double better[6] = {1.25, -1.25, 80.0, 1.0, 1.0, 1.6};
        assert_true(fly(q, better) > base);
        npgpe_quadrotor_destroy(q);
    }
}

/* k_y > 0 is the unstable sign (positive roll accelerates toward -y): the
 * flight diverges, ends early and scores the documented penalty. */
static void wrong_sign_diverges_with_finite_penalty(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double good = fly(q, rho0);
    const double bad_gains[6] = {1.0, 1.0, 80.0, 0.8, 0.8, 1.6};
    const double bad = fly(q, bad_gains);
    npgpe_flight_outcome out;
    double flown = -1.0;
    assert_int_equal(npgpe_quadrotor_last_flight(q, &out, &flown), NPGPE_OK);
    assert_true(out != NPGPE_FLIGHT_COMPLETED && out != NPGPE_FLIGHT_NONE);
    assert_true(flown > 0.0 && flown < 40.0);
    /* each of the steps left scores -30 (L1 of a 10 m error on each axis) */
    const double left = (40.0 - flown) / 0.01;
    assert_true(bad <= -30.0 * (left - 1.0));
    assert_true(bad >= -30.0 * 4000.0);
    assert_true(bad < good);
    npgpe_quadrotor_destroy(q);
}

/* A user reference: hover where it starts. At rest on its first point the
 * controller holds the exact hover speed and the return is zero. */
static void user_reference_replaces_the_default(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L2_SQUARED);
    const double t[3] = {0.0, 2.5, 5.0};
    const double xyz[9] = {1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 1.0, 2.0, 3.0};
    assert_int_equal(npgpe_quadrotor_set_reference(q, 3, t, xyz), NPGPE_OK);
    size_t n = 0, rows = 0;
    assert_int_equal(npgpe_quadrotor_get_reference(q, NULL, NULL, 0, &n), NPGPE_OK);
    assert_int_equal(n, 3);
    double tt[3], pp[9];
    assert_int_equal(npgpe_quadrotor_get_reference(q, tt, pp, 3, &n), NPGPE_OK);
    assert_memory_equal(tt, t, sizeof t);
    assert_memory_equal(pp, xyz, sizeof xyz);
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), NPGPE_OK);
    assert_int_equal(rows, 501);
    assert_true(fabs(fly(q, rho0)) < 1e-12);
    /* A step of the start state away from the reference costs. */
    const double s0[12] = {1.0, 2.0, 2.5, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(npgpe_quadrotor_set_initial_state(q, s0), NPGPE_OK);
    assert_true(fly(q, rho0) < -0.1);
    assert_int_equal(npgpe_quadrotor_set_initial_state(q, NULL), NPGPE_OK);
    assert_true(fabs(fly(q, rho0)) < 1e-12);
    npgpe_quadrotor_destroy(q);
}

static double *reference_points(npgpe_quadrotor *q, double **t)
{
    size_t n = 0;
    assert_int_equal(npgpe_quadrotor_get_reference(q, NULL, NULL, 0, &n), NPGPE_OK);
    assert_int_equal(n, 801);
    double *p = malloc(3 * n * sizeof *p);
    *t = malloc(n * sizeof **t);
    assert_int_equal(npgpe_quadrotor_get_reference(q, *t, p, n, &n), NPGPE_OK);
    assert_true((*t)[0] == 0.0 && fabs((*t)[800] - 40.0) < 1e-12);
    assert_true(p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0);
    assert_true(fabs(p[3 * 100 + 2] - 1.0) < 1e-12); /* take-off to 1 m at t = 5 s */
    return p;
}

/* The built-in references: 801 samples at 0.05 s from the origin, take-off to
 * 1 m at 5 s; the default visits the waypoints, the figure-eight climbs. */
static void default_reference_is_documented_path(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    double *t, *p = reference_points(q, &t);
    /* waypoints: at 8.5 s the first move (5 - 5.75 s) has reached (0.175, 0, 1);
     * at 12 s the second (8.5 - 9.25 s) has reached (0, 0.175, 1); back home at 40 s */
    const double a = 0.175;
    assert_true(fabs(p[3 * 170] - a) < 1e-12 && fabs(p[3 * 170 + 1]) < 1e-12);
    assert_true(fabs(p[3 * 240]) < 1e-12 && fabs(p[3 * 240 + 1] - a) < 1e-12);
    assert_true(fabs(p[3 * 800]) < 1e-12 && fabs(p[3 * 800 + 1]) < 1e-12);
    for (size_t i = 100; i <= 800; ++i)
        assert_true(fabs(p[3 * i + 2] - 1.0) < 1e-12);
    free(t);
    free(p);
    assert_int_equal(npgpe_quadrotor_use_reference(q, NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT),
                     NPGPE_OK);
    p = reference_points(q, &t);
    assert_true(fabs(p[3 * 800 + 2] - 2.0) < 1e-12);
    /* at t = 20 s (halfway through the eights, s = 1/2): x = 2 sin(2 pi), z = 1.5 */
    assert_true(fabs(p[3 * 400 + 0]) < 1e-12 && fabs(p[3 * 400 + 2] - 1.5) < 1e-12);
    free(t);
    free(p);
    /* and back to the default */
    assert_int_equal(npgpe_quadrotor_use_reference(q, NPGPE_QUADROTOR_REFERENCE_WAYPOINTS),
                     NPGPE_OK);
    p = reference_points(q, &t);
    assert_true(fabs(p[3 * 170] - a) < 1e-12);
    free(t);
    free(p);
    npgpe_quadrotor_destroy(q);
}

/* ---- bad input: the status, and nothing changed ---- */

static void create_rejects_bad_arguments(void **state)
{
    (void)state;
    npgpe_quadrotor *q = (npgpe_quadrotor *)&q;
    assert_int_equal(npgpe_quadrotor_create(NULL, NPGPE_DISTANCE_L1), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_create(&q, (npgpe_distance)3), NPGPE_EINVAL);
    assert_null(q);
    npgpe_quadrotor_destroy(NULL);
    assert_non_null(npgpe_quadrotor_last_error(NULL));
}

static void flight_calls_reject_bad_arguments(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    double ret = 42.0;
    assert_int_equal(npgpe_quadrotor_return(NULL, rho0, &ret), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_return(q, NULL, &ret), NPGPE_EINVAL);
    assert_true(strlen(npgpe_quadrotor_last_error(q)) > 0);
    assert_int_equal(npgpe_quadrotor_return(q, rho0, NULL), NPGPE_EINVAL);
    double g[6];
    memcpy(g, rho0, sizeof g);
    g[3] = NAN;
    assert_int_equal(npgpe_quadrotor_return(q, g, &ret), NPGPE_EINVAL);
    g[3] = INFINITY;
    assert_int_equal(npgpe_quadrotor_return(q, g, &ret), NPGPE_EINVAL);
    assert_true(ret == 42.0);
    npgpe_flight_outcome out = NPGPE_FLIGHT_COMPLETED;
    assert_int_equal(npgpe_quadrotor_last_flight(q, &out, NULL), NPGPE_OK);
    assert_int_equal(out, NPGPE_FLIGHT_NONE); /* nothing was flown */

    size_t rows = 7;
    double small[16 * 10];
    for (size_t i = 0; i < 160; ++i)
        small[i] = -7.0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, small, 10, &rows, &ret), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, small, 10, NULL, &ret), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_trajectory(q, g, small, 5000, &rows, &ret), NPGPE_EINVAL);
    assert_int_equal(rows, 7);
    assert_true(ret == 42.0);
    for (size_t i = 0; i < 160; ++i)
        assert_true(small[i] == -7.0);
    assert_int_equal(npgpe_quadrotor_return(q, rho0, &ret), NPGPE_OK);
    assert_string_equal(npgpe_quadrotor_last_error(q), "");
    npgpe_quadrotor_destroy(q);
}

static void dynamics_calls_reject_bad_arguments(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double wh = hover_speed();
    const double omega[4] = {wh, wh, wh, wh}, bad_omega[4] = {wh, NAN, wh, wh};
    double s[12] = {0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}, ds[12], keep[12];
    for (int i = 0; i < 12; ++i)
        ds[i] = 9.0;
    assert_int_equal(npgpe_quadrotor_derivative(NULL, s, omega, ds), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_derivative(q, NULL, omega, ds), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_derivative(q, s, NULL, ds), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_derivative(q, s, bad_omega, ds), NPGPE_EINVAL);
    s[7] = 1.57079632679489661923; /* the Euler kinematics are singular */
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_EINVAL);
    s[7] = 0.0;
    s[4] = NAN;
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_EINVAL);
    for (int i = 0; i < 12; ++i)
        assert_true(ds[i] == 9.0);
    s[4] = 0.0;
    memcpy(keep, s, sizeof s);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 0.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, -1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, NAN), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, bad_omega, 1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_integrate(q, NULL, omega, 1.0), NPGPE_EINVAL);
    assert_memory_equal(s, keep, sizeof s);
    /* A tumble past |theta| = 1.5 rad cannot be integrated: ENUMERIC, state kept. */
    const double w3 = 400.0;
    const double pitch_hard[4] = {0.0, wh, w3, wh};
    assert_int_equal(npgpe_quadrotor_integrate(q, s, pitch_hard, 5.0), NPGPE_ENUMERIC);
    assert_memory_equal(s, keep, sizeof s);
    assert_true(strlen(npgpe_quadrotor_last_error(q)) > 0);
    npgpe_quadrotor_destroy(q);
}

static void setters_reject_bad_values_and_keep_the_old(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    const double before = fly(q, rho0);
    const struct { npgpe_quadrotor_parameter p; double v; } bad[] = {
        {NPGPE_QUADROTOR_MASS, 0.0},           {NPGPE_QUADROTOR_MASS, -1.0},
        {NPGPE_QUADROTOR_MASS, NAN},           {NPGPE_QUADROTOR_INERTIA_Z, INFINITY},
        {NPGPE_QUADROTOR_GRAVITY, -9.81},      {NPGPE_QUADROTOR_CONTROL_PERIOD, 0.0},
        {NPGPE_QUADROTOR_CONTROL_PERIOD, 2.0}, {NPGPE_QUADROTOR_DISCOUNT, 0.0},
        {NPGPE_QUADROTOR_DISCOUNT, 1.5},       {NPGPE_QUADROTOR_ABS_TOLERANCE, 0.0},
        {NPGPE_QUADROTOR_REL_TOLERANCE, -1.0}, {NPGPE_QUADROTOR_OMEGA_MAX, 0.0},
        {(npgpe_quadrotor_parameter)99, 1.0},  {(npgpe_quadrotor_parameter)-1, 1.0},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; ++i) {
        assert_int_equal(npgpe_quadrotor_set_parameter(q, bad[i].p, bad[i].v), NPGPE_EINVAL);
        assert_true(strlen(npgpe_quadrotor_last_error(q)) > 0);
    }
    double v = 5.0;
    assert_int_equal(npgpe_quadrotor_get_parameter(q, (npgpe_quadrotor_parameter)99, &v), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_get_parameter(q, NPGPE_QUADROTOR_MASS, NULL), NPGPE_EINVAL);
    assert_true(v == 5.0);
    assert_int_equal(npgpe_quadrotor_set_distance(q, (npgpe_distance)0), NPGPE_EINVAL);

    const double t_bad0[2] = {0.5, 1.0}, t_dec[3] = {0.0, 2.0, 1.0}, t_nan[2] = {0.0, NAN};
    const double t_ok[2] = {0.0, 1.0}, t_short[2] = {0.0, 0.005};
    const double p3[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, p_nan[6] = {0, 0, 0, 0, NAN, 0};
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, t_bad0, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 3, t_dec, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, t_nan, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, t_ok, p_nan), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 1, t_ok, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, t_short, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, NULL, p3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_reference(q, 2, t_ok, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_use_reference(q, (npgpe_quadrotor_reference)0), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_use_reference(q, (npgpe_quadrotor_reference)3), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_use_reference(NULL, NPGPE_QUADROTOR_REFERENCE_WAYPOINTS),
                     NPGPE_EINVAL);
    size_t n = 0;
    double small_t[2], small_p[6];
    assert_int_equal(npgpe_quadrotor_get_reference(q, small_t, small_p, 2, &n), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_get_reference(q, NULL, NULL, 0, NULL), NPGPE_EINVAL);
    assert_int_equal(n, 0);
    const double s_nan[12] = {0, 0, 0, NAN, 0, 0, 0, 0, 0, 0, 0, 0};
    const double s_tilt[12] = {0, 0, 0, 0, 0, 0, 1.5, 0, 0, 0, 0, 0};
    assert_int_equal(npgpe_quadrotor_set_initial_state(q, s_nan), NPGPE_EINVAL);
    assert_int_equal(npgpe_quadrotor_set_initial_state(q, s_tilt), NPGPE_EINVAL);

    /* Nothing moved: the same parameters, reference and return. */
    assert_int_equal(npgpe_quadrotor_get_parameter(q, NPGPE_QUADROTOR_MASS, &v), NPGPE_OK);
    assert_true(v == M_OS4);
    assert_int_equal(npgpe_quadrotor_get_reference(q, NULL, NULL, 0, &n), NPGPE_OK);
    assert_int_equal(n, 801);
    assert_true(fly(q, rho0) == before);
    npgpe_quadrotor_destroy(q);
}

/* A heavier airframe needs more thrust: hover speeds of the OS4 now sink,
 * zddot = 4 b W_h^2 / m' - g, as computed here. */
static void parameters_change_the_physics(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    assert_int_equal(npgpe_quadrotor_set_parameter(q, NPGPE_QUADROTOR_MASS, 1.3), NPGPE_OK);
    const double wh = hover_speed();
    const double omega[4] = {wh, wh, wh, wh};
    const double s[12] = {0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    double ds[12];
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_OK);
    assert_true(fabs(ds[5] - (4.0 * B_THRUST * wh * wh / 1.3 - G)) < 1e-12);
    assert_true(fabs(ds[5] + G / 2.0) < 1e-9);
    /* the controller's feedforward follows the mass: rho0 still flies */
    (void)fly(q, rho0);
    npgpe_flight_outcome out;
    assert_int_equal(npgpe_quadrotor_last_flight(q, &out, NULL), NPGPE_OK);
    assert_int_equal(out, NPGPE_FLIGHT_COMPLETED);
    npgpe_quadrotor_destroy(q);
}

/* With a discount the return is sum gamma^k r_k: recomputed from the dump. */
static void discount_weights_the_steps(void **state)
{
    (void)state;
    npgpe_quadrotor *q = make(NPGPE_DISTANCE_L1);
    assert_int_equal(npgpe_quadrotor_set_parameter(q, NPGPE_QUADROTOR_DISCOUNT, 0.999), NPGPE_OK);
    size_t rows = 0, n = 0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), NPGPE_OK);
    double *buf = malloc(rows * 16 * sizeof *buf), ret;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, buf, rows, &n, &ret), NPGPE_OK);
    double J = 0.0, w = 1.0;
    for (size_t j = 1; j < n; ++j, w *= 0.999)
        for (int c = 0; c < 3; ++c)
            J -= w * fabs(buf[16 * j + 1 + c] - buf[16 * j + 13 + c]);
    assert_true(fabs(ret - J) < 1e-9 * fabs(J));
    free(buf);
    npgpe_quadrotor_destroy(q);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(defaults_are_os4),
    cmocka_unit_test(hover_at_rest_stays_at_rest),
    cmocka_unit_test(zero_thrust_is_free_fall),
    cmocka_unit_test(roll_torque_from_rotor_4_over_rotor_2),
    cmocka_unit_test(pitch_torque_from_rotor_3_over_rotor_1),
    cmocka_unit_test(yaw_from_the_drag_term),
    cmocka_unit_test(generic_state_matches_equation_3),
    cmocka_unit_test(integrator_error_against_100x_tighter_tolerance),
    cmocka_unit_test(rho0_flies_the_reference_within_its_envelope),
    cmocka_unit_test(perturbing_rho0_changes_the_return),
    cmocka_unit_test(wrong_sign_diverges_with_finite_penalty),
    cmocka_unit_test(user_reference_replaces_the_default),
    cmocka_unit_test(default_reference_is_documented_path),
    cmocka_unit_test(create_rejects_bad_arguments),
    cmocka_unit_test(flight_calls_reject_bad_arguments),
    cmocka_unit_test(dynamics_calls_reject_bad_arguments),
    cmocka_unit_test(setters_reject_bad_values_and_keep_the_old),
    cmocka_unit_test(parameters_change_the_physics),
    cmocka_unit_test(discount_weights_the_steps),
)
