/* The LQR model against truths computed here: the paper's scalar closed form,
 * a discounted Riccati iteration, finite differences of a rollout written in
 * this file, and the optimum the paper publishes (Manganini et al., IJCNN
 * 2015, Sec. V-A: rho* = -0.6037). */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include "npgpe.h"

static const double one = 1.0;

static npgpe_lqr *scalar_lqr(double gamma, size_t T)
{
    const double x0 = 10.0;
    npgpe_lqr *q = NULL;
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, gamma, T), NPGPE_OK);
    assert_non_null(q);
    return q;
}

/* J(theta) = -x0^2 (1 + theta^2) sum_{t<T} (gamma (1 + theta)^2)^t, summed term by term. */
static double paper_closed_form(double theta, double gamma, int T)
{
    double sum = 0.0, term = 1.0;
    for (int t = 0; t < T; ++t) {
        sum += term;
        term *= gamma * (1.0 + theta) * (1.0 + theta);
    }
    return -100.0 * (1.0 + theta * theta) * sum;
}

/* Maximizer of paper_closed_form on [-1, 0] by golden section. */
static double paper_maximizer(double gamma)
{
    double lo = -1.0, hi = 0.0;
    const double r = 0.5 * (sqrt(5.0) - 1.0);
    for (int it = 0; it < 200; ++it) {
        const double c = hi - r * (hi - lo), d = lo + r * (hi - lo);
        if (paper_closed_form(c, gamma, 30) > paper_closed_form(d, gamma, 30))
            hi = d;
        else
            lo = c;
    }
    return 0.5 * (lo + hi);
}

static void scalar_optimum_gamma_095_is_paper_rho_star(void **state)
{
    (void)state;
    npgpe_lqr *q = scalar_lqr(0.95, 30);
    double th = 0.0, J = 0.0;
    assert_int_equal(npgpe_lqr_optimal_gain(q, &th), NPGPE_OK);
    /* The paper's rho* = -0.6037 (Sec. V-A; it is the gamma = 0.95 optimum,
     * although the text prints gamma = 0.99), to the digit it does not print. */
    assert_true(fabs(th - (-0.6037)) < 5e-5);
    assert_true(fabs(th - paper_maximizer(0.95)) < 1e-7);      /* golden section here; its own
                                                                  resolution is ~1e-8 */
    assert_int_equal(npgpe_lqr_closed_form_return(q, &th, &J), NPGPE_OK);
    assert_true(fabs(J - (-160.3732)) < 1e-4);
    npgpe_lqr_destroy(q);
}

static void scalar_optimum_gamma_099(void **state)
{
    (void)state;
    npgpe_lqr *q = scalar_lqr(0.99, 30);
    double th = 0.0;
    assert_int_equal(npgpe_lqr_optimal_gain(q, &th), NPGPE_OK);
    assert_true(fabs(th - (-0.61525)) < 5e-6);
    assert_true(fabs(th - paper_maximizer(0.99)) < 1e-7);
    npgpe_lqr_destroy(q);
}

/* dJ/dtheta of the paper's closed form, analytically:
 * J' = -x0^2 (2 theta S + (1 + theta^2) S'), S' = sum_t t c^(t-1) 2 gamma (1 + theta). */
static double paper_slope(double theta, double gamma, int T)
{
    const double c = gamma * (1.0 + theta) * (1.0 + theta);
    double S = 0.0, dS = 0.0, term = 1.0;
    for (int t = 0; t < T; ++t) {
        S += term;
        if (t > 0)
            dS += t * (term / c) * 2.0 * gamma * (1.0 + theta);
        term *= c;
    }
    return -100.0 * (2.0 * theta * S + (1.0 + theta * theta) * dS);
}

/* The optimum is a stationary point of the closed form to ~1e-10: the Newton
 * correction J'/J'' there (analytic J', J'' ~ -593) is below 1e-10. */
static void scalar_optimum_is_stationary_to_1e10(void **state)
{
    (void)state;
    const double gammas[] = {0.95, 0.99};
    for (int i = 0; i < 2; ++i) {
        npgpe_lqr *q = scalar_lqr(gammas[i], 30);
        double th = 0.0;
        assert_int_equal(npgpe_lqr_optimal_gain(q, &th), NPGPE_OK);
        const double h = 1e-5;
        const double curv = (paper_slope(th + h, gammas[i], 30) - paper_slope(th - h, gammas[i], 30)) / (2 * h);
        assert_true(curv < -500.0);
        assert_true(fabs(paper_slope(th, gammas[i], 30) / curv) < 1e-10);
        npgpe_lqr_destroy(q);
    }
}

static void scalar_values_match_paper_closed_form(void **state)
{
    (void)state;
    npgpe_lqr *q = scalar_lqr(0.95, 30);
    const double thetas[] = {-0.1, -0.6, -1.7, 0.2, 0.05, -2.0};
    for (size_t i = 0; i < sizeof thetas / sizeof *thetas; ++i) {
        double roll = 0.0, closed = 0.0;
        const double truth = paper_closed_form(thetas[i], 0.95, 30);
        assert_int_equal(npgpe_lqr_return(q, &thetas[i], &roll), NPGPE_OK);
        assert_int_equal(npgpe_lqr_closed_form_return(q, &thetas[i], &closed), NPGPE_OK);
        assert_true(fabs(roll - truth) <= 1e-12 * fabs(truth));
        assert_true(fabs(closed - truth) <= 1e-12 * fabs(truth));
    }
    double J;
    const double th = -0.1;
    assert_int_equal(npgpe_lqr_closed_form_return(q, &th, &J), NPGPE_OK);
    /* The closed form as a geometric series, c = 0.95 (1 - 0.1)^2 = 0.7695:
     * J = -100 (1 + 0.01) (1 - c^30) / (1 - c) = -438.0089 (by hand). */
    assert_true(fabs(J - (-438.009)) < 1e-3);
    npgpe_lqr_destroy(q);
}

static void scalar_infinite_horizon_gain_solves_quadratic(void **state)
{
    (void)state;
    const double gammas[] = {0.95, 0.99};
    for (int i = 0; i < 2; ++i) {
        const double g = gammas[i];
        npgpe_lqr *q = scalar_lqr(g, 30);
        /* gamma P^2 + (1 - 2 gamma) P - 1 = 0, positive root; K = -gamma P / (1 + gamma P). */
        const double P = (-(1 - 2 * g) + sqrt((1 - 2 * g) * (1 - 2 * g) + 4 * g)) / (2 * g);
        const double K = -g * P / (1 + g * P);
        double th = 0.0, Pl = 0.0;
        assert_int_equal(npgpe_lqr_infinite_horizon_gain(q, &th, &Pl), NPGPE_OK);
        assert_true(fabs(th - K) < 1e-12);
        assert_true(fabs(Pl - P) < 1e-11 * P);
        npgpe_lqr_destroy(q);
    }
}

/* A 3-state, 2-input system: rollout and closed form agree to 1e-12. */
static const double A3[9] = {1.0, 0.1, 0.0, -0.2, 0.9, 0.3, 0.05, 0.0, 1.02};
static const double B3[6] = {0.0, 0.1, 0.5, 0.0, 0.1, 0.2};
static const double Q3[9] = {2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5};
static const double R3[4] = {0.4, 0.1, 0.1, 0.3};
static const double x03[3] = {1.0, -2.0, 0.5};

static void rollout_equals_closed_form_general(void **state)
{
    (void)state;
    const size_t horizons[] = {1, 2, 7, 30, 64, 100, 257};
    const double gains[][6] = {{-0.2, 0.1, 0.0, 0.3, -0.5, -0.1},
                               {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
                               {-1.0, 0.4, 0.2, -0.3, 0.1, -0.8}};
    for (size_t h = 0; h < sizeof horizons / sizeof *horizons; ++h) {
        npgpe_lqr *q = NULL;
        assert_int_equal(npgpe_lqr_create(&q, 3, 2, A3, B3, Q3, R3, x03, 0.97, horizons[h]), NPGPE_OK);
        for (size_t k = 0; k < 3; ++k) {
            double roll = 0.0, closed = 0.0;
            assert_int_equal(npgpe_lqr_return(q, gains[k], &roll), NPGPE_OK);
            assert_int_equal(npgpe_lqr_closed_form_return(q, gains[k], &closed), NPGPE_OK);
            assert_true(roll < 0.0);
            assert_true(fabs(roll - closed) <= 1e-12 * fabs(roll));
        }
        npgpe_lqr_destroy(q);
    }
}

/* ---- a 2-D case against a discounted Riccati iteration done here ---- */

static const double A2[4] = {1.0, 0.1, 0.0, 1.0}; /* discretized double integrator */
static const double B2[2] = {0.005, 0.1};
static const double Q2[4] = {1.0, 0.0, 0.0, 0.1};
static const double R2[1] = {0.01};
static const double x02[2] = {1.0, 0.0};

/* P <- Q + g A'PA - g^2 A'PB (R + g B'PB)^-1 B'PA, m = 1, until it stops moving. */
static void riccati_iteration_2d(double g, double K[2])
{
    double P[4] = {Q2[0], Q2[1], Q2[2], Q2[3]};
    for (int it = 0; it < 200000; ++it) {
        double PA[4], PB[2], ATPA[4], BTPA[2], BTPB;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                PA[2 * i + j] = P[2 * i] * A2[j] + P[2 * i + 1] * A2[2 + j];
        for (int i = 0; i < 2; ++i)
            PB[i] = P[2 * i] * B2[0] + P[2 * i + 1] * B2[1];
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                ATPA[2 * i + j] = A2[i] * PA[j] + A2[2 + i] * PA[2 + j];
        for (int j = 0; j < 2; ++j)
            BTPA[j] = B2[0] * PA[j] + B2[1] * PA[2 + j];
        BTPB = B2[0] * PB[0] + B2[1] * PB[1];
        const double s = R2[0] + g * BTPB;
        double Pn[4], diff = 0.0;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                Pn[2 * i + j] = Q2[2 * i + j] + g * ATPA[2 * i + j] - g * g * BTPA[i] * BTPA[j] / s;
                diff = fmax(diff, fabs(Pn[2 * i + j] - P[2 * i + j]));
            }
        memcpy(P, Pn, sizeof P);
        if (diff < 1e-15 * fabs(P[0]))
            break;
    }
    /* K = -g (R + g B'PB)^-1 B'PA with the final P. */
    double PA[4], BTPA[2], BTPB;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
            PA[2 * i + j] = P[2 * i] * A2[j] + P[2 * i + 1] * A2[2 + j];
    for (int j = 0; j < 2; ++j)
        BTPA[j] = B2[0] * PA[j] + B2[1] * PA[2 + j];
    BTPB = B2[0] * (P[0] * B2[0] + P[1] * B2[1]) + B2[1] * (P[2] * B2[0] + P[3] * B2[1]);
    for (int j = 0; j < 2; ++j)
        K[j] = -g * BTPA[j] / (R2[0] + g * BTPB);
}

/* The discounted return of u = K x by simulation, written here. */
static npgpe_lqr *two_dim_lqr(size_t T)
{
    npgpe_lqr *q = NULL;
    assert_int_equal(npgpe_lqr_create(&q, 2, 1, A2, B2, Q2, R2, x02, 0.95, T), NPGPE_OK);
    assert_non_null(q);
    return q;
}

/* The gain the handle gives matches the Riccati iteration here to rel_tol. */
static void assert_riccati_gain(const double K[2], double rel_tol)
{
    double truth[2];
    riccati_iteration_2d(0.95, truth);
    for (int j = 0; j < 2; ++j)
        assert_true(fabs(K[j] - truth[j]) < rel_tol * (1.0 + fabs(truth[j])));
}

static double rollout_2d(const double K[2], double g, int T)
{
    double x[2] = {x02[0], x02[1]}, J = 0.0, w = 1.0;
    for (int t = 0; t < T; ++t) {
        const double u = K[0] * x[0] + K[1] * x[1];
        J -= w * (Q2[0] * x[0] * x[0] + 2 * Q2[1] * x[0] * x[1] + Q2[3] * x[1] * x[1] + R2[0] * u * u);
        const double x0n = A2[0] * x[0] + A2[1] * x[1] + B2[0] * u;
        const double x1n = A2[2] * x[0] + A2[3] * x[1] + B2[1] * u;
        x[0] = x0n;
        x[1] = x1n;
        w *= g;
    }
    return J;
}

static void two_dim_infinite_horizon_gain_matches_riccati_iteration(void **state)
{
    (void)state;
    npgpe_lqr *q = two_dim_lqr(50);
    double K[2];
    assert_int_equal(npgpe_lqr_infinite_horizon_gain(q, K, NULL), NPGPE_OK);
    assert_riccati_gain(K, 1e-9);
    npgpe_lqr_destroy(q);
}

/* Over a long horizon the finite-horizon optimum is the Riccati gain
 * (the tail weighs gamma^T = 0.95^1500 ~ 1e-34). */
static void two_dim_long_horizon_optimum_is_riccati_gain(void **state)
{
    (void)state;
    npgpe_lqr *q = two_dim_lqr(1500);
    double K[2];
    assert_int_equal(npgpe_lqr_optimal_gain(q, K), NPGPE_OK);
    assert_riccati_gain(K, 1e-6);
    npgpe_lqr_destroy(q);
}

/* Over a short horizon the optimum differs from the Riccati gain and is a
 * maximum of the rollout written here: no coordinate step improves it, and
 * its finite-difference gradient vanishes. */
static void two_dim_short_horizon_optimum_maximizes_rollout(void **state)
{
    (void)state;
    const int T = 12;
    npgpe_lqr *q = two_dim_lqr((size_t)T);
    double K[2], ric[2];
    assert_int_equal(npgpe_lqr_optimal_gain(q, K), NPGPE_OK);
    riccati_iteration_2d(0.95, ric);
    assert_true(fabs(K[0] - ric[0]) > 1e-3); /* the horizon matters here */
    const double J = rollout_2d(K, 0.95, T);
    for (int j = 0; j < 2; ++j) {
        const double h = 1e-4 * (1.0 + fabs(K[j]));
        double Kp[2] = {K[0], K[1]}, Km[2] = {K[0], K[1]};
        Kp[j] += h;
        Km[j] -= h;
        const double Jp = rollout_2d(Kp, 0.95, T), Jm = rollout_2d(Km, 0.95, T);
        assert_true(Jp <= J && Jm <= J);
        const double slope = (Jp - Jm) / (2 * h), curv = (Jp - 2 * J + Jm) / (h * h);
        assert_true(fabs(slope / curv) < 1e-7 * (1.0 + fabs(K[j])));
    }
    npgpe_lqr_destroy(q);
}

/* |1 + theta| = 6 over 1000 steps: the true return, about -1e1558, is beyond
 * the double range and saturates; it is never NaN. */
static void unstable_gain_saturates_finite(void **state)
{
    (void)state;
    npgpe_lqr *q = scalar_lqr(1.0, 1000);
    const double th = 5.0;
    double roll = 0.0, closed = 0.0;
    assert_int_equal(npgpe_lqr_return(q, &th, &roll), NPGPE_OK);
    assert_int_equal(npgpe_lqr_closed_form_return(q, &th, &closed), NPGPE_OK);
    assert_true(isfinite(roll) && isfinite(closed));
    assert_true(roll == -DBL_MAX && closed == -DBL_MAX);
    npgpe_lqr_destroy(q);

    /* Unstable but representable: exact. */
    q = scalar_lqr(1.0, 30);
    const double th2 = 0.5; /* |1.5|^60 ~ 3.7e10 */
    double r2 = 0.0;
    assert_int_equal(npgpe_lqr_return(q, &th2, &r2), NPGPE_OK);
    const double truth = paper_closed_form(th2, 1.0, 30);
    assert_true(fabs(r2 - truth) <= 1e-12 * fabs(truth));
    npgpe_lqr_destroy(q);
}

/* ---- bad input: the status, and nothing changed ---- */

static void create_rejects_bad_arguments(void **state)
{
    (void)state;
    const double x0 = 10.0, nan = NAN, two = 2.0, neg = -1.0;
    npgpe_lqr *q = (npgpe_lqr *)&q; /* a non-NULL sentinel */
    assert_int_equal(npgpe_lqr_create(NULL, 1, 1, &one, &one, &one, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 0, 1, &one, &one, &one, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    assert_null(q);
    assert_int_equal(npgpe_lqr_create(&q, 1, 0, &one, &one, &one, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, NULL, &one, &one, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, NULL, 0.9, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &nan, &one, &one, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, 1.5, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, NAN, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, -0.1, 30), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, 0.9, 0), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &neg, &one, &x0, 0.9, 30), NPGPE_EINVAL);
    const double zero = 0.0;
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &zero, &x0, 0.9, 30), NPGPE_EINVAL);
    const double Qasym[4] = {1.0, 0.5, 0.0, 1.0};
    const double A22[4] = {1, 0, 0, 1}, B21[2] = {1, 1}, x0_2[2] = {1, 1};
    assert_int_equal(npgpe_lqr_create(&q, 2, 1, A22, B21, Qasym, &two, x0_2, 0.9, 30), NPGPE_EINVAL);
    const double Qindef[4] = {1.0, 2.0, 2.0, 1.0};
    assert_int_equal(npgpe_lqr_create(&q, 2, 1, A22, B21, Qindef, &two, x0_2, 0.9, 30), NPGPE_EINVAL);
    assert_null(q);
}

static void calls_reject_bad_arguments_and_change_nothing(void **state)
{
    (void)state;
    npgpe_lqr *q = scalar_lqr(0.95, 30);
    double ret = 123.0, th = 7.0;
    const double nan = NAN, inf = INFINITY, good = -0.3;
    assert_int_equal(npgpe_lqr_return(NULL, &good, &ret), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_return(q, NULL, &ret), NPGPE_EINVAL);
    assert_true(strlen(npgpe_lqr_last_error(q)) > 0);
    assert_int_equal(npgpe_lqr_return(q, &good, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_return(q, &nan, &ret), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_closed_form_return(q, &inf, &ret), NPGPE_EINVAL);
    assert_true(ret == 123.0);
    assert_int_equal(npgpe_lqr_optimal_gain(q, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_optimal_gain(NULL, &th), NPGPE_EINVAL);
    assert_int_equal(npgpe_lqr_infinite_horizon_gain(q, NULL, NULL), NPGPE_EINVAL);
    assert_true(th == 7.0);
    assert_non_null(npgpe_lqr_last_error(NULL));
    assert_int_equal(npgpe_lqr_state_dim(NULL), 0);
    /* A success clears the message and the handle still works as before. */
    assert_int_equal(npgpe_lqr_return(q, &good, &ret), NPGPE_OK);
    assert_string_equal(npgpe_lqr_last_error(q), "");
    assert_true(fabs(ret - paper_closed_form(good, 0.95, 30)) <= 1e-12 * fabs(ret));
    assert_int_equal(npgpe_lqr_state_dim(q), 1);
    assert_int_equal(npgpe_lqr_input_dim(q), 1);
    npgpe_lqr_destroy(q);
    npgpe_lqr_destroy(NULL);
}

/* With x0 = 0 every gain returns 0; the optimal gain is the Riccati gain. */
static void zero_initial_state_returns_riccati_gain(void **state)
{
    (void)state;
    const double x0 = 0.0;
    npgpe_lqr *q = NULL;
    assert_int_equal(npgpe_lqr_create(&q, 1, 1, &one, &one, &one, &one, &x0, 0.95, 30), NPGPE_OK);
    double th = 0.0, K = 0.0, J = 1.0;
    assert_int_equal(npgpe_lqr_optimal_gain(q, &th), NPGPE_OK);
    assert_int_equal(npgpe_lqr_infinite_horizon_gain(q, &K, NULL), NPGPE_OK);
    assert_true(th == K);
    assert_int_equal(npgpe_lqr_return(q, &th, &J), NPGPE_OK);
    assert_true(J == 0.0);
    npgpe_lqr_destroy(q);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(scalar_optimum_gamma_095_is_paper_rho_star),
    cmocka_unit_test(scalar_optimum_gamma_099),
    cmocka_unit_test(scalar_optimum_is_stationary_to_1e10),
    cmocka_unit_test(scalar_values_match_paper_closed_form),
    cmocka_unit_test(scalar_infinite_horizon_gain_solves_quadratic),
    cmocka_unit_test(rollout_equals_closed_form_general),
    cmocka_unit_test(two_dim_infinite_horizon_gain_matches_riccati_iteration),
    cmocka_unit_test(two_dim_long_horizon_optimum_is_riccati_gain),
    cmocka_unit_test(two_dim_short_horizon_optimum_maximizes_rollout),
    cmocka_unit_test(unstable_gain_saturates_finite),
    cmocka_unit_test(create_rejects_bad_arguments),
    cmocka_unit_test(calls_reject_bad_arguments_and_change_nothing),
    cmocka_unit_test(zero_initial_state_returns_riccati_gain),
)
