/* Returns of very different magnitudes. The running sums are rescaled by
 * powers of two (core/score_estimator.hpp, core/return_scale.hpp), so no
 * finite return overflows them silently: a batch mixing 1e-300 ... 1e300 and
 * 1e308 gives a finite step, or NPGPE_ENUMERIC from the step when the new
 * mean would leave [-1e300, 1e300] (first-order methods, whose step grows
 * with the returns), with the handle unchanged; never a NaN. Scaling every
 * return by 2^k leaves the Newton step bit-identical. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include <cmocka.h>
#include "../test_main.h"

#include <npgpe.h>

#define D 3
#define BATCH 16

static const double mean0[D] = {0.5, -1.0, 2.0}, sigma0[D] = {0.1, 0.2, 0.3};

static npgpe *make(npgpe_method m, int antithetic, npgpe_estimator est, size_t batch)
{
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, m, D, mean0, sigma0, batch, 4242), NPGPE_OK);
    if (m != NPGPE_NEWTON)
        assert_int_equal(npgpe_set_step_size(h, 1e-3), NPGPE_OK);
    else
        assert_int_equal(npgpe_set_estimator(h, est), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, antithetic), NPGPE_OK);
    return h;
}

/* 10 - q / (1 + q / 100), q a quadratic form peaking at (1, -0.5, 2.5):
 * bounded, so that a return times 2^1000 stays finite wherever the mean goes. */
static double quadratic(const double *t)
{
    const double q = (t[0] - 1) * (t[0] - 1) + 2 * (t[1] + 0.5) * (t[1] + 0.5) + 0.5 * (t[2] - 2.5) * (t[2] - 2.5);
    return 10.0 - q / (1.0 + q / 100.0);
}

static void expect_finite(const npgpe *h)
{
    double v[D * D], b[2];
    assert_int_equal(npgpe_get_mean(h, v), NPGPE_OK);
    for (int i = 0; i < D; ++i)
        assert_true(isfinite(v[i]) && fabs(v[i]) <= 1e300);
    assert_int_equal(npgpe_get_gradient(h, v), NPGPE_OK);
    for (int i = 0; i < D; ++i)
        assert_false(isnan(v[i])); /* may overflow to +-inf as a reported number, never NaN */
    assert_int_equal(npgpe_get_baselines(h, &b[0], &b[1]), NPGPE_OK);
    assert_false(isnan(b[0]) || isnan(b[1]));
}

static void test_mixed_magnitudes_give_a_finite_step_or_enumeric(void **state)
{
    (void)state;
    const double mags[] = {1e-300, -1e-300, 1e300, -1e300, 1e308, -1e308, 1.0, 1e-10, 1e150, 5e-324,
                           -1.7976931348623157e308, 1.7976931348623157e308, 0.0, 1e200, -3.0, 1e-200};
    for (int m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m)
        for (int anti = 0; anti < 2; ++anti)
            for (int est = 0; est < (m == NPGPE_NEWTON ? 2 : 1); ++est)
                for (int rep = 0; rep < 4; ++rep) {
                    npgpe *h = make((npgpe_method)m, anti, (npgpe_estimator)est, BATCH);
                    double theta[D];
                    uint64_t id;
                    for (size_t i = 0; i < BATCH; ++i) {
                        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                        const double r = mags[(i * 7 + (size_t)rep * 3) % BATCH] * (1.0 + 0.01 * quadratic(theta));
                        assert_int_equal(npgpe_report_return(h, id, isfinite(r) ? r : mags[i]), NPGPE_OK);
                    }
                    size_t n0 = 0, n1 = 0;
                    assert_int_equal(npgpe_save(h, NULL, 0, &n0), NPGPE_OK);
                    unsigned char *before = malloc(n0), *after = malloc(n0);
                    assert_int_equal(npgpe_save(h, before, n0, &n0), NPGPE_OK);
                    const npgpe_status s = npgpe_step(h);
                    if (s == NPGPE_ENUMERIC) {
                        assert_true(npgpe_last_error(h)[0] != '\0');
                        assert_int_equal(npgpe_save(h, after, n0, &n1), NPGPE_OK);
                        assert_memory_equal(before, after, n0);
                    } else {
                        assert_int_equal(s, NPGPE_OK);
                    }
                    expect_finite(h);
                    free(before);
                    free(after);
                    npgpe_destroy(h);
                }
}

/* Many returns near the largest double: their sum is about 1e311, which
 * unscaled sums would turn into inf and then NaN. */
static void test_a_large_batch_of_returns_near_dbl_max_does_not_overflow(void **state)
{
    (void)state;
    for (int anti = 0; anti < 2; ++anti) {
        npgpe *h = make(NPGPE_NEWTON, anti, NPGPE_ESTIMATOR_SCORE, 1000);
        double theta[D];
        uint64_t id;
        for (size_t i = 0; i < 1000; ++i) {
            assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
            assert_int_equal(npgpe_report_return(h, id, 1e308 * (0.5 + 0.01 * quadratic(theta))), NPGPE_OK);
        }
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        expect_finite(h);
        double mu[D];
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        /* The scale of the returns does not matter to Newton: towards the optimum. */
        assert_true(fabs(mu[0] - 1.0) < fabs(mean0[0] - 1.0));
        npgpe_destroy(h);
    }
}

/* Newton's direction -H^-1 g does not depend on the scale of the returns:
 * with every return times 2^k the whole trajectory is bit-identical. The
 * paper's rule down to 2^-900 (at 2^-1000 the halved pair differences of
 * antithetic sampling reach the subnormal range, where doubles keep fewer
 * bits); the noise-aware rule, whose standard errors square the returns'
 * deviations, down to 2^-400 (see npgpe_set_safeguard). */
static void test_newton_trajectory_is_invariant_to_power_of_two_return_scales(void **state)
{
    (void)state;
    const int scales[2][4] = {{-400, -200, 600, 1000}, {-900, -600, 600, 1000}};
    for (int paper = 0; paper < 2; ++paper)
    for (int anti = 0; anti < 2; ++anti)
        for (int est = 0; est < 2; ++est) {
            double ref[5][D];
            for (int k = -1; k < 4; ++k) {
                npgpe *h = make(NPGPE_NEWTON, anti, (npgpe_estimator)est, 24);
                if (paper)
                    assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
                double theta[D], mu[D];
                uint64_t id;
                for (int it = 0; it < 5; ++it) {
                    for (size_t i = 0; i < 24; ++i) {
                        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                        const double r = quadratic(theta) / 16.0;
                        assert_int_equal(npgpe_report_return(h, id, k < 0 ? r : ldexp(r, scales[paper][k])), NPGPE_OK);
                    }
                    const npgpe_status s = npgpe_step(h);
                    if (s != NPGPE_OK)
                        fail_msg("antithetic %d estimator %d scale 2^%d iteration %d: %s", anti, est,
                                 k < 0 ? 0 : scales[paper][k], it, npgpe_last_error(h));
                    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
                    if (k < 0)
                        memcpy(ref[it], mu, sizeof mu);
                    else if (memcmp(ref[it], mu, sizeof mu) != 0)
                        fail_msg("antithetic %d estimator %d: returns times 2^%d moved mu differently at "
                                 "iteration %d (%.17g vs %.17g)", anti, est, scales[paper][k], it, mu[0], ref[it][0]);
                }
                npgpe_destroy(h);
            }
        }
}

/* Returns near 1e299 over a sigma of 1e-50 give a gradient beyond the
 * double range (reported as +-inf), while the slope g^T direction the step
 * control works with is an increase of the return, and finite. Under each
 * searching step control every state along the way saves, loads, and saves
 * again to the same bytes. */
static void test_a_gradient_beyond_the_double_range_keeps_the_search_savable(void **state)
{
    (void)state;
    static unsigned char blob[1 << 16], again[1 << 16];
    const double sigma[D] = {1.0, 1e-50, 0.3};
    const npgpe_step_control controls[2] = {NPGPE_STEP_LINE_SEARCH, NPGPE_STEP_TRUST_REGION};
    for (int c = 0; c < 2; ++c) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, D, mean0, sigma, BATCH, 7), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, controls[c]), NPGPE_OK);
        int overflowed = 0;
        for (int phase = 0; phase < 12; ++phase) {
            double theta[D];
            uint64_t id;
            while (npgpe_asks_left(h) > 0) {
                assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                assert_int_equal(npgpe_report_return(h, id, -4.5e298 * quadratic(theta)), NPGPE_OK);
            }
            assert_int_equal(npgpe_step(h), NPGPE_OK);
            expect_finite(h);
            double g[D];
            assert_int_equal(npgpe_get_gradient(h, g), NPGPE_OK);
            overflowed |= isinf(g[1]);
            size_t n = 0, m = 0;
            assert_int_equal(npgpe_save(h, blob, sizeof blob, &n), NPGPE_OK);
            npgpe *g2 = NULL;
            char why[256];
            if (npgpe_load(&g2, blob, n) != NPGPE_OK) {
                npgpe_validate_checkpoint(blob, n, why, sizeof why);
                fail_msg("control %d phase %d: the saved state does not load: %s", (int)controls[c], phase, why);
            }
            assert_int_equal(npgpe_save(g2, again, sizeof again, &m), NPGPE_OK);
            assert_true(m == n && memcmp(blob, again, n) == 0);
            npgpe_destroy(h);
            h = g2;
        }
        assert_true(overflowed); /* the case this test is about did arise */
        npgpe_destroy(h);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_mixed_magnitudes_give_a_finite_step_or_enumeric),
    cmocka_unit_test(test_a_large_batch_of_returns_near_dbl_max_does_not_overflow),
    cmocka_unit_test(test_newton_trajectory_is_invariant_to_power_of_two_return_scales),
    cmocka_unit_test(test_a_gradient_beyond_the_double_range_keeps_the_search_savable),
)
