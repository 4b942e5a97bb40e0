/**
 * @file
 * Reference models bundled with libnpgpe (Section V of the paper): the
 * discrete-time linear-quadratic regulator with its exact optimum, and the
 * 6-DoF quadrotor of Eq. (3) under cascaded PD control.
 *
 * Included by npgpe.h; the conventions stated there hold here too:
 *  - NPGPE_OK (0) on success, a negative npgpe_status on failure, and a failed
 *    call changes nothing: neither the handle nor any output argument.
 *  - Each handle keeps the message of its last failure (npgpe_lqr_last_error,
 *    npgpe_quadrotor_last_error); a successful call clears it.
 *  - Nothing prints, aborts or throws. A NULL handle gives NPGPE_EINVAL.
 *  - Distinct handles may be used from distinct threads at once (one model
 *    handle per thread); one handle must not be used by two threads at once.
 * Matrices are row-major arrays of doubles.
 */
#ifndef NPGPE_MODELS_H
#define NPGPE_MODELS_H

#include "npgpe.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ==== Linear-quadratic regulator ========================================== */

/**
 * x_{t+1} = A x_t + B u_t, u_t = K x_t (theta = K, m x n, row-major),
 * r_t = -(x_t^T Q x_t + u_t^T R u_t), return J(K) = sum_{t=0}^{T-1} gamma^t r_t
 * from the fixed initial state x0 over the horizon T.
 *
 * Returns that overflow the double range (an unstable gain over a long
 * horizon) saturate at -DBL_MAX: every return is finite, never NaN, and a
 * saturated return compares below every other.
 */
typedef struct npgpe_lqr npgpe_lqr; /**< opaque */

/**
 * Creates the problem. n >= 1 states, m >= 1 inputs (n, m <= 1000);
 * A: n*n, B: n*m, Q: n*n symmetric positive semi-definite, R: m*m symmetric
 * positive definite (symmetry to 1e-12 relative to the largest entry), x0: n,
 * all finite; 0 <= gamma <= 1; horizon >= 1. The arrays are copied.
 * On success *out is a new handle for npgpe_lqr_destroy; on failure *out is
 * set to NULL (if out is not NULL). Returns NPGPE_EINVAL, NPGPE_ENOMEM.
 */
NPGPE_API npgpe_status npgpe_lqr_create(npgpe_lqr **out, size_t n, size_t m, const double *A,
                                        const double *B, const double *Q, const double *R,
                                        const double *x0, double gamma, size_t horizon);

/** Why npgpe_lqr_create refuses these arguments, in msg (the validate twin of
 * a create function, see npgpe_validate_create): returns what it would (but
 * NPGPE_ENOMEM), makes nothing, writes "" for arguments it accepts. */
NPGPE_API npgpe_status npgpe_lqr_validate_create(size_t n, size_t m, const double *A,
                                                 const double *B, const double *Q, const double *R,
                                                 const double *x0, double gamma, size_t horizon,
                                                 char *msg, size_t msg_cap);

/** Releases the handle. NULL is a no-op. */
NPGPE_API void npgpe_lqr_destroy(npgpe_lqr *q);

/**
 * The return J(theta) by rollout: T steps of the closed loop, rewards summed
 * with their discount. theta: m*n finite doubles. Writes *ret.
 * NPGPE_EINVAL for a NULL pointer or a non-finite theta.
 * O(T n (n + m)) and no allocation: the rollout works in the handle's own
 * workspace, which is why a handle serves one thread at a time (above).
 */
NPGPE_API npgpe_status npgpe_lqr_return(const npgpe_lqr *q, const double *theta, double *ret);

/**
 * The same return in closed form, without stepping through the horizon:
 * J = -x0^T P_T x0 with P_T = sum_{t<T} F^t^T M F^t, F = sqrt(gamma)(A + B K),
 * M = Q + K^T R K. P_T is built by doubling, S_{2k} = S_k + (F^k)^T S_k F^k
 * and S_{k+1} = M + F^T S_k F along the binary digits of T: O(n^3 log T).
 * Same arguments, errors and saturation as npgpe_lqr_return.
 */
NPGPE_API npgpe_status npgpe_lqr_closed_form_return(const npgpe_lqr *q, const double *theta,
                                                    double *ret);

/**
 * The gain maximizing the finite-horizon closed form, written to theta_star
 * (m*n doubles).
 *  n = m = 1: global. Every maximizer lies in |theta| <= |A/B| (outside it
 *    the t = 0 cost Q + R theta^2 alone exceeds the whole cost of the
 *    deadbeat gain -A/B), which is scanned on a grid of min(64 T + 2048,
 *    32768) points; the best grid point is then refined by bisection on the
 *    analytic derivative, to |dtheta| <= 1e-13 (1 + |theta|). (B = 0 or
 *    A = 0: theta* = 0.)
 *  otherwise: Newton's method on the closed form with its analytic gradient
 *    and a Hessian from central differences of that gradient, with a
 *    backtracking line search and ascent-safe eigenvalue modification, started
 *    from the infinite-horizon gain (or from K = 0 when that does not exist);
 *    a local maximizer, stopped when |grad| <= 1e-11 |J| / (1 + |K|).
 *    Cost O(T n^3) time and O(T n) memory per gradient.
 * When x0 = 0 every gain is optimal (J = 0); the infinite-horizon gain is
 * written if it exists, else zeros.
 * Returns NPGPE_EINVAL (NULL pointer), NPGPE_ENUMERIC (the search did not
 * converge: no finite return from the start, or, over short horizons, a
 * supremum approached only as |K| grows without bound), NPGPE_ENOMEM.
 */
NPGPE_API npgpe_status npgpe_lqr_optimal_gain(const npgpe_lqr *q, double *theta_star);

/**
 * The infinite-horizon optimal gain of the discounted problem (horizon and x0
 * ignored): K = -gamma (R + gamma B^T P B)^-1 B^T P A with P the stabilizing
 * solution of the discounted Riccati equation
 *   P = Q + gamma A^T P A - gamma^2 A^T P B (R + gamma B^T P B)^-1 B^T P A,
 * found by the structure-preserving doubling algorithm on (sqrt(gamma) A,
 * sqrt(gamma) B). theta (m*n doubles) and P (n*n doubles) receive the gain
 * and the solution; P may be NULL.
 * NPGPE_ENUMERIC when the doubling does not converge within 100 iterations
 * or its gain does not make sqrt(gamma) (A + B K) stable (no stabilizing
 * solution: (sqrt(gamma) A, B) not stabilizable). gamma = 0 gives K = 0, P = Q.
 */
NPGPE_API npgpe_status npgpe_lqr_infinite_horizon_gain(const npgpe_lqr *q, double *theta,
                                                       double *P);

/** n (states) and m (inputs) of the problem; 0 for NULL. */
NPGPE_API size_t npgpe_lqr_state_dim(const npgpe_lqr *q);
/** m, the number of inputs (see npgpe_lqr_state_dim); 0 for NULL. */
NPGPE_API size_t npgpe_lqr_input_dim(const npgpe_lqr *q);

/** The message of the handle's last failure, "" after a success, a fixed text
 * for NULL; never NULL. Valid until the next call on the handle. */
NPGPE_API const char *npgpe_lqr_last_error(const npgpe_lqr *q);

/* ==== Quadrotor ============================================================ */

/**
 * State (12 doubles, SI units, angles in radians):
 *   (x, y, z, xdot, ydot, zdot, phi, theta, psi, p, q, r)
 * position of the centre of mass and its velocity in the inertial frame
 * (z up), ZYX Euler angles roll phi, pitch theta, yaw psi, and the body
 * angular velocity (p, q, r).
 *
 * Rotors (rad/s), in the body frame, "+" configuration, arm length l:
 *   rotor 1 at (+l, 0), rotor 2 at (0, -l), rotor 3 at (-l, 0), rotor 4 at (0, +l);
 *   rotors 1 and 3 spin opposite to 2 and 4. Thrust b Omega_i^2 along body z,
 *   drag torque d Omega_i^2 about it.
 *   Omega_R = -Omega_1 + Omega_2 - Omega_3 + Omega_4, the residual rotor speed
 *   of the gyroscopic terms.
 *
 * Dynamics, Eq. (3) of the paper (with its pitch-kinematics typo corrected to
 * thetadot = q cos(phi) - r sin(phi)), U = b sum Omega_i^2:
 *   xddot = U (cos psi cos phi sin theta + sin phi sin psi) / m
 *   yddot = U (sin psi cos phi sin theta - sin phi cos psi) / m
 *   zddot = U cos theta cos phi / m - g
 *   pdot  = (I_y - I_z)/I_x q r + b l/I_x (Omega_4^2 - Omega_2^2) - J_m/I_x q Omega_R
 *   qdot  = (I_z - I_x)/I_y p r + b l/I_y (Omega_3^2 - Omega_1^2) - J_m/I_y p Omega_R
 *   rdot  = (I_x - I_y)/I_z p q + d/I_z (-Omega_1^2 + Omega_2^2 - Omega_3^2 + Omega_4^2)
 *   phidot = p + q sin phi tan theta + r cos phi tan theta
 *   thetadot = q cos phi - r sin phi
 *   psidot = q sin phi / cos theta + r cos phi / cos theta
 * So a positive roll accelerates toward -y and a positive pitch toward +x.
 *
 * Closed loop (npgpe_quadrotor_return): at every control period the cascaded
 * PD controller with gains rho = [k_x, k_y, k_z, k_phi, k_theta, k_psi] sets
 * the rotor speeds, held constant (zero-order hold) while GSL's rk8pd
 * (Prince-Dormand 8(7), adaptive) integrates Eq. (3) to the next period. The
 * reward of step k is r_k = -d(xi(t_{k+1}), xi_ref(t_{k+1})), d the chosen
 * distance between position and reference position, and the return is
 * sum_k gamma^k r_k over the reference's duration. The controller and
 * defaults are documented in README.md ("Bundled models"), the calibration of
 * the default reference in docs/table2.md; in short:
 *   theta_set = 0.5 tanh(k_x (e_x + 0.5 edot_x) / 0.5),   (heading frame)
 *   phi_set   = 0.5 tanh(k_y (e_y + 0.5 edot_y) / 0.5),
 *   U = (m g + k_z (e_z + 0.2 edot_z)) / (cos phi cos theta),
 *   tau_phi = k_phi (phi_set - phi - 0.2 phidot), likewise theta,
 *   tau_psi = k_psi (0 - psi - 0.2 psidot),
 * mixed into Omega_i^2 and clipped to [0, Omega_max^2]. e = reference - position.
 *
 * Built-in references (npgpe_quadrotor_reference), both 40 s, 801 points at
 * 0.05 s, starting at rest at the origin with a 5 s take-off to (0, 0, 1):
 *   NPGPE_QUADROTOR_REFERENCE_WAYPOINTS (the default): then ten 0.75 s moves
 *     between waypoints at 1 m altitude, one every 3.5 s from 5 s: to
 *     (0.175, 0), twice round the diamond (0.175, 0) -> (0, 0.175) ->
 *     (-0.175, 0) -> (0, -0.175) -> (0.175, 0) m, and back to the origin.
 *     Calibrated so that rho0 = [1, -1, 80, 0.8, 0.8, 1.6] scores the paper's
 *     Table II returns of rho0 (R = -225.6 for d1, -14.45 for d2) within 5 %
 *     (see docs/table2.md).
 *   NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT: then two figure-eights
 *     x = 2 sin a, y = sin 2a (a = 4 pi s, s a quintic smoothstep from 5 to
 *     35 s) climbing to 2 m, and a hold at (0, 0, 2) until 40 s.
 * rho0 flies both stably.
 *
 * Divergence: a flight ends early when the state is not finite, |phi| or
 * |theta| exceeds 1.4 rad, a position coordinate is farther than the maximum
 * position error (default 10 m) from the reference, or the integrator fails.
 * Each remaining step then scores the worst in-envelope reward,
 * -d(e_max (1, 1, 1)) (30 m for L1, 300 m^2 for L2 squared, at 10 m), with its
 * discount. The return stays finite, and diverging never pays: a diverged
 * flight scores at most what it would have scored staying anywhere inside the
 * envelope for its remaining steps.
 */
typedef struct npgpe_quadrotor npgpe_quadrotor; /**< opaque */

typedef enum { NPGPE_DISTANCE_L1 = 1, NPGPE_DISTANCE_L2_SQUARED = 2 } npgpe_distance;

/** Settable values; enum values are part of the ABI and never renumbered. */
typedef enum {
    NPGPE_QUADROTOR_MASS = 0,               /**< m, kg                  (0.65) */
    NPGPE_QUADROTOR_INERTIA_X = 1,          /**< I_x, kg m^2            (7.5e-3) */
    NPGPE_QUADROTOR_INERTIA_Y = 2,          /**< I_y, kg m^2            (7.5e-3) */
    NPGPE_QUADROTOR_INERTIA_Z = 3,          /**< I_z, kg m^2            (1.3e-2) */
    NPGPE_QUADROTOR_ARM_LENGTH = 4,         /**< l, m                   (0.23) */
    NPGPE_QUADROTOR_THRUST_COEFF = 5,       /**< b, N s^2               (3.13e-5) */
    NPGPE_QUADROTOR_DRAG_COEFF = 6,         /**< d, N m s^2             (7.5e-7) */
    NPGPE_QUADROTOR_ROTOR_INERTIA = 7,      /**< J_m, kg m^2            (6e-5) */
    NPGPE_QUADROTOR_GRAVITY = 8,            /**< g, m/s^2               (9.81) */
    NPGPE_QUADROTOR_OMEGA_MAX = 9,          /**< rotor speed limit, rad/s (400) */
    NPGPE_QUADROTOR_CONTROL_PERIOD = 10,    /**< zero-order-hold period, s (0.01) */
    NPGPE_QUADROTOR_DISCOUNT = 11,          /**< gamma of the return    (1) */
    NPGPE_QUADROTOR_ABS_TOLERANCE = 12,     /**< rk8pd absolute tolerance (1e-9) */
    NPGPE_QUADROTOR_REL_TOLERANCE = 13,     /**< rk8pd relative tolerance (1e-9) */
    NPGPE_QUADROTOR_MAX_POSITION_ERROR = 14 /**< divergence bound, m    (10) */
} npgpe_quadrotor_parameter;

/** How the last flight ended. */
typedef enum {
    NPGPE_FLIGHT_NONE = 0,               /**< no flight since create or the last setter */
    NPGPE_FLIGHT_COMPLETED = 1,          /**< flew the whole reference */
    NPGPE_FLIGHT_DIVERGED_NONFINITE = 2, /**< a state became NaN or infinite */
    NPGPE_FLIGHT_DIVERGED_ATTITUDE = 3,  /**< |phi| or |theta| > 1.4 rad */
    NPGPE_FLIGHT_DIVERGED_POSITION = 4,  /**< position error beyond its bound */
    NPGPE_FLIGHT_DIVERGED_INTEGRATOR = 5 /**< rk8pd could not meet its tolerance */
} npgpe_flight_outcome;

/** The built-in references; enum values are part of the ABI and never renumbered. */
typedef enum {
    NPGPE_QUADROTOR_REFERENCE_WAYPOINTS = 1,   /**< the default, calibrated for Table II */
    NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT = 2 /**< two climbing figure-eights */
} npgpe_quadrotor_reference;

/** Columns of a trajectory row: t, the 12 states, the 3 reference coordinates. */
#define NPGPE_QUADROTOR_TRAJECTORY_COLUMNS 16

/**
 * Creates a quadrotor with the OS4 parameters, the default reference
 * (NPGPE_QUADROTOR_REFERENCE_WAYPOINTS, see above and
 * npgpe_quadrotor_get_reference), the start at rest on the
 * reference's first point and the distance d for the reward. All GSL
 * workspaces are allocated here, none during a flight.
 * On failure *out is set to NULL (if out is not NULL). Returns NPGPE_EINVAL
 * (NULL out, unknown distance), NPGPE_ENOMEM.
 */
NPGPE_API npgpe_status npgpe_quadrotor_create(npgpe_quadrotor **out, npgpe_distance d);

/** Why npgpe_quadrotor_create refuses d, in msg (the validate twin of a
 * create function, see npgpe_validate_create): returns what it would (but
 * NPGPE_ENOMEM), makes nothing, writes "" for a d it accepts. */
NPGPE_API npgpe_status npgpe_quadrotor_validate_create(npgpe_distance d, char *msg, size_t msg_cap);

/** Releases the handle. NULL is a no-op. */
NPGPE_API void npgpe_quadrotor_destroy(npgpe_quadrotor *q);

/**
 * Flies the closed loop with the PD gains (6 finite doubles, rho above) and
 * writes the return to *ret; the return is a deterministic function of the
 * gains and the settings. A diverged flight still succeeds (see divergence
 * above; npgpe_quadrotor_last_flight tells). NPGPE_EINVAL for NULL pointers or
 * non-finite gains.
 */
NPGPE_API npgpe_status npgpe_quadrotor_return(npgpe_quadrotor *q, const double gains[6],
                                              double *ret);

/**
 * Flies like npgpe_quadrotor_return and records it: row j (16 doubles, see
 * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS) holds t_j, the state at t_j and the
 * reference position at t_j, for j = 0 (the start) .. the last step flown.
 * With buf NULL: *rows receives the rows a full flight needs (steps + 1) and
 * nothing is flown (gains and ret are not read). Otherwise capacity (rows available in buf) must be at
 * least that many (NPGPE_EINVAL if not, nothing written); *rows receives the
 * rows written (fewer after a divergence) and *ret the return (ret may be
 * NULL).
 */
NPGPE_API npgpe_status npgpe_quadrotor_trajectory(npgpe_quadrotor *q, const double gains[6],
                                                  double *buf, size_t capacity, size_t *rows,
                                                  double *ret);

/**
 * How the last flight (return or trajectory) ended, and the time it reached:
 * the reference's duration when completed, else the last control time at
 * which the state was inside the envelope. NPGPE_FLIGHT_NONE (time 0) before
 * the first flight and after any setter. Either pointer may be NULL.
 */
NPGPE_API npgpe_status npgpe_quadrotor_last_flight(const npgpe_quadrotor *q,
                                                   npgpe_flight_outcome *outcome,
                                                   double *time_flown);

/**
 * The raw dynamics, Eq. (3): dstate = f(state, omega), no saturation applied
 * to omega (Omega_1..Omega_4 in rad/s, any finite sign). state: 12 finite
 * doubles with |theta| < pi/2 (NPGPE_EINVAL otherwise, the kinematics are
 * singular there). dstate may alias neither input.
 */
NPGPE_API npgpe_status npgpe_quadrotor_derivative(const npgpe_quadrotor *q, const double state[12],
                                                  const double omega[4], double dstate[12]);

/**
 * Advances state (12 doubles, in place) by `duration` seconds (0 < duration
 * <= 3600) with the rotor speeds held at omega (finite, not saturated), using
 * the handle's rk8pd integrator and tolerances: the building block for a
 * user's own controller at a zero-order hold. state needs |theta| < 1.5 rad.
 * On failure (NPGPE_EINVAL for bad input, NPGPE_ENUMERIC when the state
 * leaves the finite range, |theta| reaches 1.5 rad, or rk8pd cannot meet its
 * tolerance within 1e5 steps) state is left as it was.
 */
NPGPE_API npgpe_status npgpe_quadrotor_integrate(npgpe_quadrotor *q, double state[12],
                                                 const double omega[4], double duration);

/**
 * Sets one value (see npgpe_quadrotor_parameter for units and defaults).
 * Physical values must be finite and > 0 (rotor inertia and gravity >= 0);
 * control period in [1e-4, 1] s, not longer than the reference and at most
 * 1e7 steps over it;
 * discount in (0, 1]; absolute tolerance in [1e-14, 1e-2], relative in
 * [0, 1e-2]; maximum position error > 0. NPGPE_EINVAL otherwise, or for an
 * unknown parameter.
 */
NPGPE_API npgpe_status npgpe_quadrotor_set_parameter(npgpe_quadrotor *q,
                                                     npgpe_quadrotor_parameter which,
                                                     double value);
/** Writes the current value of one parameter to *value. NPGPE_EINVAL for an
 * unknown parameter or a NULL pointer. */
NPGPE_API npgpe_status npgpe_quadrotor_get_parameter(const npgpe_quadrotor *q,
                                                     npgpe_quadrotor_parameter which,
                                                     double *value);

/** Selects the distance of the reward. NPGPE_EINVAL for an unknown value. */
NPGPE_API npgpe_status npgpe_quadrotor_set_distance(npgpe_quadrotor *q, npgpe_distance d);

/**
 * Replaces the reference: n >= 2 points, times t (n doubles, t[0] = 0,
 * strictly increasing, finite, t[n-1] <= 3600 s) and positions xyz (3n
 * doubles, row-major, finite), interpolated by a natural cubic spline per
 * coordinate (so its velocity, used by the derivative terms, is continuous).
 * The flight lasts floor(t[n-1] / control period) steps (at least one needed,
 * else NPGPE_EINVAL). NPGPE_ENOMEM possible. The default start state follows
 * the new first point.
 */
NPGPE_API npgpe_status npgpe_quadrotor_set_reference(npgpe_quadrotor *q, size_t n, const double *t,
                                                     const double *xyz);

/**
 * Replaces the reference by a built-in one (NPGPE_QUADROTOR_REFERENCE_*,
 * described above), as npgpe_quadrotor_set_reference would with its points:
 * the default start state follows its first point. NPGPE_EINVAL for an
 * unknown value, NPGPE_ENOMEM possible; on failure the reference is unchanged.
 */
NPGPE_API npgpe_status npgpe_quadrotor_use_reference(npgpe_quadrotor *q,
                                                     npgpe_quadrotor_reference which);

/**
 * Copies the reference's points out. With t and xyz both NULL, *n receives the
 * number of points (the size query). Otherwise capacity (points available in
 * t, and 3*capacity doubles in xyz) must be at least that number (NPGPE_EINVAL
 * if not), and *n receives it. The default reference is 801 points at 0.05 s.
 */
NPGPE_API npgpe_status npgpe_quadrotor_get_reference(const npgpe_quadrotor *q, double *t,
                                                     double *xyz, size_t capacity, size_t *n);

/**
 * Sets the start state of every flight (12 finite doubles, |phi|, |theta|
 * <= 1.4 rad). NULL restores the default: at rest, level, at the reference's
 * first point.
 */
NPGPE_API npgpe_status npgpe_quadrotor_set_initial_state(npgpe_quadrotor *q, const double state[12]);

/** The message of the handle's last failure, "" after a success, a fixed text
 * for NULL; never NULL. Valid until the next call on the handle. */
NPGPE_API const char *npgpe_quadrotor_last_error(const npgpe_quadrotor *q);

#ifdef __cplusplus
}
#endif

#endif /**< NPGPE_MODELS_H */
