/* Box bounds (npgpe_set_bounds): no theta handed out lies outside the box, the
 * estimators are those of J(T(u)) (checked against quadrature of the
 * transform as npgpe.h documents it), an optimum on a face of the box is
 * reached, and T is exactly the identity away from the bounds. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

/* ---- T of npgpe.h, written from its documentation ----------------------- */

static double margin(double lo, double hi, double bound)
{
    if (!isfinite(bound))
        return 0.0;
    return fmin(0.5 * (hi - lo), (1.0 + fabs(bound)) / 20.0);
}

static double doc_transform(double u, double lo, double hi)
{
    const double al = margin(lo, hi, lo), au = margin(lo, hi, hi);
    const double a = isfinite(lo) ? lo - al : -INFINITY, b = isfinite(hi) ? hi + au : INFINITY;
    /* Mirror into [a, b]: about a, about b, periodic when both are finite. */
    for (int k = 0; k < 1000 && (u < a || u > b); ++k)
        u = u < a ? 2.0 * a - u : 2.0 * b - u;
    if (isfinite(lo) && u < lo + al)
        return lo + (u - lo + al) * (u - lo + al) / (4.0 * al);
    if (isfinite(hi) && u > hi - au)
        return hi - (u - hi - au) * (u - hi - au) / (4.0 * au);
    return u;
}

/* ---- the samples ---------------------------------------------------------- */

static int inside(const double *x, const double *lo, const double *hi, size_t d)
{
    for (size_t i = 0; i < d; ++i)
        if (!(x[i] >= lo[i] && x[i] <= hi[i]))
            return 0;
    return 1;
}

static double box_objective(const void *ctx, const double *theta)
{
    const double *c = ctx; /* -|theta - c|^2 */
    double s = 0.0;
    for (int i = 0; i < 3; ++i)
        s += (theta[i] - c[i]) * (theta[i] - c[i]);
    return -s;
}

/* Wide exploration (sigma 5 against boxes of width 1 to 3), every method and
 * phase: batch samples, antithetic mirrors, line-search candidates, the mean
 * and the best all lie in the box, one-sided bounds included. */
static void test_no_theta_handed_out_lies_outside_the_box(void **state)
{
    (void)state;
    const double lo[3] = {0.0, -INFINITY, -1.0}, hi[3] = {1.0, 2.0, INFINITY};
    const double mu0[3] = {0.5, 0.0, 0.0}, sigma[3] = {5.0, 5.0, 5.0}, c[3] = {3.0, 4.0, -5.0};
    for (int variant = 0; variant < 4; ++variant) {
        npgpe *h = NULL;
        const npgpe_method m = variant == 0 ? NPGPE_PGPE : NPGPE_NEWTON;
        assert_int_equal(npgpe_create(&h, m, 3, mu0, sigma, 40, 100 + (uint64_t)variant), NPGPE_OK);
        assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
        if (variant == 2)
            assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
        if (variant == 3)
            assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
        size_t asked = 0;
        for (int it = 0; it < 200 && asked < 2000; ++it) {
            double theta[3], mean[3], best[3];
            uint64_t id;
            while (npgpe_asks_left(h) > 0) {
                assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                if (!inside(theta, lo, hi, 3))
                    fail_msg("variant %d: theta (%g, %g, %g) outside the box", variant, theta[0],
                             theta[1], theta[2]);
                assert_int_equal(npgpe_report_return(h, id, box_objective(c, theta)), NPGPE_OK);
                ++asked;
            }
            if (npgpe_step(h) != NPGPE_OK)
                npgpe_discard_batch(h);
            npgpe_get_mean(h, mean);
            npgpe_get_best(h, best, NULL);
            assert_true(inside(mean, lo, hi, 3) && inside(best, lo, hi, 3));
        }
        npgpe_destroy(h);
    }
}

/* Every theta is T(mu + sigma z): with sigma this large the samples cover the
 * mirrored and periodic branches, and each is checked against the documented
 * T of the u the test reconstructs from a twin handle without bounds (same
 * seed, same draws). */
static void test_thetas_are_the_documented_transform_of_the_unbounded_draws(void **state)
{
    (void)state;
    const double lo[3] = {0.0, -INFINITY, -1.0}, hi[3] = {1.0, 2.0, INFINITY};
    const double mu0[3] = {0.5, 0.0, 0.0}, sigma[3] = {5.0, 5.0, 5.0};
    npgpe *bounded = NULL, *free_ = NULL;
    assert_int_equal(npgpe_create(&bounded, NPGPE_NEWTON, 3, mu0, sigma, 400, 7), NPGPE_OK);
    assert_int_equal(npgpe_create(&free_, NPGPE_NEWTON, 3, mu0, sigma, 400, 7), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(bounded, lo, hi), NPGPE_OK);
    double mapped[400 * 3], u[400 * 3];
    uint64_t ids[400];
    assert_int_equal(npgpe_sample_batch(bounded, 400, mapped, ids), NPGPE_OK);
    assert_int_equal(npgpe_sample_batch(free_, 400, u, ids), NPGPE_OK);
    size_t beyond = 0;
    for (size_t k = 0; k < 400 * 3; ++k) {
        const size_t i = k % 3;
        assert_true(fabs(mapped[k] - doc_transform(u[k], lo[i], hi[i])) <= 1e-12 * (1.0 + fabs(u[k])));
        beyond += u[k] < lo[i] - 1.0 || u[k] > hi[i] + 1.0;
    }
    assert_true(beyond > 100); /* the folded branches were exercised */
    npgpe_destroy(bounded);
    npgpe_destroy(free_);
}

/* Bounds near the ends of the double range, where the margins' squares and
 * products overflow: a box of width 1.5e290 at -1.157e294 and one of
 * [1e200, 2e200] (margin 5e198), each with the mean inside a margin, and
 * boxes spanning [-DBL_MAX, DBL_MAX] and [-DBL_MAX, +inf). The mean stays
 * where npgpe_get_mean gave it (T(T^-1(x)) = x up to rounding), and every
 * theta handed out is finite and inside the box. */
static void test_bounds_at_the_ends_of_the_double_range(void **state)
{
    (void)state;
    static const struct {
        double lo, hi, mu, sigma;
    } cases[] = {
        {-1.1571177700455409e294, -1.1569697892604904e294, -1.1571177684284101e294, 1e50},
        {1e200, 2e200, 1.01e200, 1e50},
        {1e200, 2e200, 1.995e200, 1e50},
        {-DBL_MAX, DBL_MAX, 1.0, 1e50},
        {-DBL_MAX, INFINITY, -1e300, 1e50},
        {-INFINITY, DBL_MAX, 1e300, 1e50},
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        npgpe *h = NULL;
        const double mu = cases[c].mu, sigma = cases[c].sigma;
        assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 1, &mu, &sigma, 64, 3), NPGPE_OK);
        assert_int_equal(npgpe_set_bounds(h, &cases[c].lo, &cases[c].hi), NPGPE_OK);
        double m = 0.0;
        assert_int_equal(npgpe_get_mean(h, &m), NPGPE_OK);
        assert_true(isfinite(m) && fabs(m - mu) <= 1e-12 * fabs(mu));
        double theta[64];
        uint64_t ids[64];
        assert_int_equal(npgpe_sample_batch(h, 64, theta, ids), NPGPE_OK);
        for (size_t k = 0; k < 64; ++k)
            assert_true(isfinite(theta[k]) && theta[k] >= cases[c].lo && theta[k] <= cases[c].hi);
        npgpe_destroy(h);
    }
}

/* Away from the bounds T is exactly the identity: a run inside a wide box
 * is bit-identical to the same run without bounds. */
static void test_wide_bounds_leave_the_trajectory_bit_identical(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    const double mu0[3] = {0.5, 0.5, 0.5}, sigma[3] = {0.1, 0.1, 0.1};
    const double lo[3] = {-50, -50, -INFINITY}, hi[3] = {50, INFINITY, 50};
    npgpe *a = NULL, *b = NULL;
    assert_int_equal(npgpe_create(&a, NPGPE_NEWTON, 3, mu0, sigma, 40, 21), NPGPE_OK);
    assert_int_equal(npgpe_create(&b, NPGPE_NEWTON, 3, mu0, sigma, 40, 21), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(b, lo, hi), NPGPE_OK);
    assert_same_run(a, b, quadratic_objective, &q, 6);
    npgpe_destroy(a);
    npgpe_destroy(b);
}

/* ---- estimator consistency --------------------------------------------------- */

static double bounded_quadratic(const void *ctx, const double *theta)
{
    (void)ctx; /* J(theta) = -(theta - 0.8)^2 on the box [0, 1] */
    return -(theta[0] - 0.8) * (theta[0] - 0.8);
}

/* E over u ~ N(mu, s^2) of J(T(u)) times w(z), z = (u - mu)/s, and of its
 * square, by Simpson's rule on mu +- 12 s. */
static void quadrature(double mu, double s, int which, double *mean, double *second)
{
    const int n = 200000; /* even */
    const double a = mu - 12.0 * s, h = 24.0 * s / n;
    double m = 0.0, m2 = 0.0;
    for (int k = 0; k <= n; ++k) {
        const double u = a + k * h, z = (u - mu) / s;
        const double t = doc_transform(u, 0.0, 1.0);
        const double J = bounded_quadratic(NULL, &t);
        const double w = which == 0 ? z / s : (z * z - 1.0) / (s * s); /* score of mu, of the Hessian */
        const double phi = exp(-0.5 * z * z) / 2.5066282746310002 /* sqrt(2 pi) */ / s;
        const double c = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        m += c * phi * J * w;
        m2 += c * phi * J * w * J * w;
    }
    *mean = m * h / 3.0;
    *second = m2 * h / 3.0;
}

/* On J = -(theta - 0.8)^2 over [0, 1], with sigma 0.3 the transform matters
 * (the upper margin begins at 0.9): the gradient and Hessian estimates of
 * N = 20000 samples, baselines off, agree with d/dmu and d2/dmu2 of
 * E J(T(u)) by quadrature within 4 standard errors, the standard error
 * sqrt(Var(J w)/N) also by quadrature. A clipped (non-smooth) box, or T
 * applied inconsistently, gives a different expectation. */
static void test_estimates_are_those_of_the_transformed_objective(void **state)
{
    (void)state;
    const double mu0 = 0.75, sigma = 0.3, lo = 0.0, hi = 1.0;
    const size_t N = 20000;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 1, &mu0, &sigma, N, 31), NPGPE_OK);
    assert_int_equal(npgpe_set_double_sampling(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
    assert_int_equal(npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(h, &lo, &hi), NPGPE_OK);
    double m;
    npgpe_get_mean(h, &m);
    assert_true(m == mu0); /* 0.75 is in the identity part: u = theta */
    assert_int_equal(run_batch(h, bounded_quadratic, NULL, NULL, NULL), NPGPE_OK);
    double g, H;
    npgpe_get_gradient(h, &g);
    npgpe_get_hessian(h, &H);
    double g_true, g2, H_true, H2;
    quadrature(mu0, sigma, 0, &g_true, &g2);
    quadrature(mu0, sigma, 1, &H_true, &H2);
    const double se_g = sqrt((g2 - g_true * g_true) / (double)N);
    const double se_H = sqrt((H2 - H_true * H_true) / (double)N);
    print_message("gradient %g vs %g (se %g), Hessian %g vs %g (se %g)\n", g, g_true, se_g, H, H_true, se_H);
    assert_true(fabs(g - g_true) < 4.0 * se_g);
    assert_true(fabs(H - H_true) < 4.0 * se_H);
    /* Without the transform (J of the raw u), the gradient would be that of
     * -(mu - 0.8)^2, 0.1, and the Hessian -2: the test tells them apart. */
    assert_true(fabs(g_true - 0.1) > 8.0 * se_g || fabs(H_true + 2.0) > 8.0 * se_H);
    npgpe_destroy(h);
}

/* ---- an optimum on a face --------------------------------------------------- */

/* J = -|theta - c|^2 with c = (1.5, 0.3, -2) outside the box [0, 1]^2 x
 * [-1, inf): the constrained maximum is the projection (1, 0.3, -1), on two
 * faces. Newton PGPE with a line search or a trust region and adaptive
 * sigma reaches it from the centre. (Unit steps keep the noise of their
 * estimates, a fraction of sigma, in the interior coordinates as well.) */
static void test_an_optimum_on_a_face_is_reached(void **state)
{
    (void)state;
    const double lo[3] = {0.0, 0.0, -1.0}, hi[3] = {1.0, 1.0, INFINITY}, c[3] = {1.5, 0.3, -2.0};
    const double want[3] = {1.0, 0.3, -1.0};
    const double mu0[3] = {0.5, 0.5, 0.5}, sigma[3] = {0.2, 0.2, 0.2};
    for (int control = NPGPE_STEP_LINE_SEARCH; control <= NPGPE_STEP_TRUST_REGION; ++control) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, mu0, sigma, 200, 41), NPGPE_OK);
        assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, (npgpe_step_control)control), NPGPE_OK);
        assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_max_evaluations(h, 20000), NPGPE_OK);
        assert_int_equal(npgpe_set_no_progress_iterations(h, 0), NPGPE_OK);
        for (;;) {
            if (npgpe_should_stop(h) != NPGPE_STOP_NONE)
                break;
            if (npgpe_asks_left(h) > 0) {
                double theta[3];
                uint64_t id;
                assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                assert_int_equal(npgpe_report_return(h, id, box_objective(c, theta)), NPGPE_OK);
            } else if (npgpe_step(h) != NPGPE_OK) {
                fail_msg("step: %s", npgpe_last_error(h));
            }
        }
        double mean[3], best[3];
        npgpe_get_mean(h, mean);
        npgpe_get_best(h, best, NULL);
        print_message("control %d: mean %.6f %.6f %.6f, best %.6f %.6f %.6f\n", control, mean[0],
                      mean[1], mean[2], best[0], best[1], best[2]);
        for (int i = 0; i < 3; ++i) {
            assert_true(fabs(mean[i] - want[i]) < 1e-3);
            assert_true(fabs(best[i] - want[i]) < 1e-3);
        }
        npgpe_destroy(h);
    }
}

/* ---- the setter's contract ---------------------------------------------------- */

static void test_bounds_refusals_name_the_coordinate_and_change_nothing(void **state)
{
    (void)state;
    const double mu0[2] = {0.5, 0.5}, sigma[2] = {0.1, 0.1};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 10, 1), NPGPE_OK);
    double lo[2], hi[2];
    assert_int_equal(npgpe_get_bounds(h, lo, hi), NPGPE_OK);
    assert_true(lo[0] == -INFINITY && lo[1] == -INFINITY && hi[0] == INFINITY && hi[1] == INFINITY);
    const double ok_lo[2] = {0.0, -INFINITY}, ok_hi[2] = {1.0, 0.5};
    assert_int_equal(npgpe_set_bounds(h, ok_lo, ok_hi), NPGPE_OK);
    const struct {
        double lo[2], hi[2];
        const char *needle;
    } bad[] = {
        {{0.0, NAN}, {1.0, 1.0}, "coordinate 1"},
        {{0.0, 0.0}, {1.0, -1.0}, "coordinate 1"},
        {{INFINITY, 0.0}, {INFINITY, 1.0}, "coordinate 0"},
        {{0.0, -INFINITY}, {1.0, -INFINITY}, "coordinate 1"},
        {{0.6, 0.0}, {1.0, 1.0}, "outside"}, /* the mean 0.5 would lie outside */
    };
    for (size_t k = 0; k < sizeof bad / sizeof *bad; ++k) {
        assert_int_equal(npgpe_set_bounds(h, bad[k].lo, bad[k].hi), NPGPE_EINVAL);
        assert_non_null(strstr(npgpe_last_error(h), bad[k].needle));
        npgpe_get_bounds(h, lo, hi);
        assert_true(lo[0] == 0.0 && lo[1] == -INFINITY && hi[0] == 1.0 && hi[1] == 0.5);
    }
    double theta[2];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(h, NULL, NULL), NPGPE_ESTATE);
    npgpe_discard_batch(h);
    /* NULL sides remove the bounds; equal bounds fix a coordinate. */
    assert_int_equal(npgpe_set_bounds(h, NULL, NULL), NPGPE_OK);
    npgpe_get_bounds(h, lo, hi);
    assert_true(lo[0] == -INFINITY && hi[1] == INFINITY);
    const double fix_lo[2] = {0.5, -INFINITY}, fix_hi[2] = {0.5, INFINITY};
    assert_int_equal(npgpe_set_bounds(h, fix_lo, fix_hi), NPGPE_OK);
    for (int k = 0; k < 10; ++k) {
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        assert_true(theta[0] == 0.5);
    }
    npgpe_destroy(h);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_bounds_at_the_ends_of_the_double_range),
    cmocka_unit_test(test_no_theta_handed_out_lies_outside_the_box),
    cmocka_unit_test(test_thetas_are_the_documented_transform_of_the_unbounded_draws),
    cmocka_unit_test(test_wide_bounds_leave_the_trajectory_bit_identical),
    cmocka_unit_test(test_estimates_are_those_of_the_transformed_objective),
    cmocka_unit_test(test_an_optimum_on_a_face_is_reached),
    cmocka_unit_test(test_bounds_refusals_name_the_coordinate_and_change_nothing),
)
