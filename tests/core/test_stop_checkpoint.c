/* Checkpoints of the stop settings, the best so far and the bounds (format
 * version 2): they survive save/load mid-batch and the loaded handle goes on
 * exactly as the saved one; a version-1 blob still loads, with the settings
 * of a new handle. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"
#include "blob_layout.h"
#include "data/v1_blobs.h"

static unsigned char *save(const npgpe *h, size_t *len)
{
    assert_int_equal(npgpe_save(h, NULL, 0, len), NPGPE_OK);
    unsigned char *b = malloc(*len);
    assert_non_null(b);
    assert_int_equal(npgpe_save(h, b, *len, NULL), NPGPE_OK);
    return b;
}

static double box_objective(const void *ctx, const double *theta)
{
    (void)ctx;
    return -(theta[0] - 2.0) * (theta[0] - 2.0) - (theta[1] + 0.5) * (theta[1] + 0.5);
}

static void ask_tell_n(npgpe *h, int n, double *last_theta)
{
    for (int k = 0; k < n; ++k) {
        uint64_t id;
        assert_int_equal(npgpe_sample(h, last_theta, &id), NPGPE_OK);
        assert_int_equal(npgpe_report_return(h, id, box_objective(NULL, last_theta)), NPGPE_OK);
    }
}

static void assert_same_settings(const npgpe *a, const npgpe *b)
{
    uint64_t na, nb;
    double ta, tb, xa, xb, la[2], lb[2], ua[2], ub[2], ba[2], bb[2], ra, rb;
    size_t pa, pb;
    npgpe_get_max_evaluations(a, &na);
    npgpe_get_max_evaluations(b, &nb);
    npgpe_get_target_return(a, &ta);
    npgpe_get_target_return(b, &tb);
    npgpe_get_xtol(a, &xa);
    npgpe_get_xtol(b, &xb);
    npgpe_get_no_progress_iterations(a, &pa);
    npgpe_get_no_progress_iterations(b, &pb);
    npgpe_get_bounds(a, la, ua);
    npgpe_get_bounds(b, lb, ub);
    assert_true(na == nb && ta == tb && xa == xb && pa == pb);
    assert_memory_equal(la, lb, sizeof la);
    assert_memory_equal(ua, ub, sizeof ua);
    assert_int_equal(npgpe_evaluations(a), npgpe_evaluations(b));
    assert_int_equal(npgpe_should_stop(a), npgpe_should_stop(b));
    assert_int_equal(npgpe_get_best(a, ba, &ra), npgpe_get_best(b, bb, &rb));
    if (npgpe_evaluations(a) > 0) {
        assert_memory_equal(ba, bb, sizeof ba);
        assert_true(ra == rb);
    }
}

/* Saved mid-batch and mid-line-search with every setting changed, a loaded
 * handle reports the same settings, best and stop reason, and its run
 * continues identically to the original's up to the budget. */
static void test_settings_best_and_bounds_survive_save_and_load(void **state)
{
    (void)state;
    const double mu0[2] = {0.5, 0.0}, sigma[2] = {0.3, 0.3}, lo[2] = {0.0, -INFINITY}, hi[2] = {1.0, 0.0};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 20, 77), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(npgpe_set_max_evaluations(h, 300), NPGPE_OK);
    assert_int_equal(npgpe_set_target_return(h, 10.0), NPGPE_OK);
    assert_int_equal(npgpe_set_xtol(h, 1e-9), NPGPE_OK);
    assert_int_equal(npgpe_set_no_progress_iterations(h, 50), NPGPE_OK);
    double theta[2], ta[2], tb[2];
    for (int save_at = 0; save_at < 3; ++save_at) {
        /* 0: fresh; 1: mid-batch; 2: inside the line search */
        if (save_at == 1)
            ask_tell_n(h, 7, theta);
        if (save_at == 2) {
            ask_tell_n(h, 13, theta);
            assert_int_equal(npgpe_step(h), NPGPE_OK);
            ask_tell_n(h, 1, theta);
        }
        size_t len;
        unsigned char *blob = save(h, &len);
        npgpe *g = NULL;
        assert_int_equal(npgpe_load(&g, blob, len), NPGPE_OK);
        free(blob);
        assert_same_settings(h, g);
        /* Both run on to the budget in lockstep; the original is kept. */
        size_t len2;
        unsigned char *keep = save(h, &len2);
        npgpe *a = NULL;
        assert_int_equal(npgpe_load(&a, keep, len2), NPGPE_OK);
        free(keep);
        while (npgpe_should_stop(a) == NPGPE_STOP_NONE) {
            assert_int_equal(npgpe_asks_left(a), npgpe_asks_left(g));
            if (npgpe_asks_left(a) > 0) {
                ask_tell_n(a, 1, ta);
                ask_tell_n(g, 1, tb);
                assert_memory_equal(ta, tb, sizeof ta);
            } else {
                assert_int_equal(npgpe_step(a), npgpe_step(g));
            }
            assert_same_settings(a, g);
        }
        assert_int_equal(npgpe_should_stop(g), NPGPE_STOP_MAX_EVALUATIONS);
        npgpe_destroy(a);
        npgpe_destroy(g);
    }
    npgpe_destroy(h);
}

/* A blob written by libnpgpe 1.0.0 (format version 1, before the stop
 * criteria existed; data/v1_blobs.h) loads with the settings of a new
 * handle: no budget, no target, no xtol, the default no-progress patience,
 * nothing told, no best, no bounds. (That it continues as written is
 * test_checkpoint's.) */
static void test_a_version_1_blob_loads_with_default_settings(void **state)
{
    (void)state;
    npgpe *g = NULL;
    char msg[256];
    assert_int_equal(npgpe_validate_checkpoint(v1_blob_newton, sizeof v1_blob_newton, msg, sizeof msg), NPGPE_OK);
    assert_int_equal(npgpe_load(&g, v1_blob_newton, sizeof v1_blob_newton), NPGPE_OK);
    uint64_t n;
    double t, x, b[2], lo[2], hi[2];
    size_t p;
    npgpe_get_max_evaluations(g, &n);
    npgpe_get_target_return(g, &t);
    npgpe_get_xtol(g, &x);
    npgpe_get_no_progress_iterations(g, &p);
    assert_true(n == 0 && t == INFINITY && x == 0.0 && p == 20);
    assert_int_equal(npgpe_evaluations(g), 0);
    assert_int_equal(npgpe_get_best(g, b, NULL), NPGPE_ESTATE);
    assert_int_equal(npgpe_get_bounds(g, lo, hi), NPGPE_OK);
    for (int i = 0; i < 2; ++i)
        assert_true(lo[i] == -INFINITY && hi[i] == INFINITY);
    npgpe_destroy(g);
}

static void test_a_best_outside_the_bounds_is_corrupt(void **state)
{
    (void)state;
    const double mu0[1] = {0.5}, sigma[1] = {0.3}, lo[1] = {0.0}, hi[1] = {1.0};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 1, mu0, sigma, 4, 3), NPGPE_OK);
    assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
    double theta[1];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_int_equal(npgpe_report_return(h, id, -theta[0] * theta[0]), NPGPE_OK);
    size_t len;
    unsigned char *blob = save(h, &len);
    /* The best theta is the one field holding the told theta itself (the
     * pending table stores perturbations, the mean is 0.5): find it by value
     * rather than by an offset that every new field would move. */
    size_t best_theta_at = 0, found = 0;
    for (size_t k = BLOB_HEADER; k + 8 <= len - 4; ++k)
        if (get_f64(blob + k) == theta[0]) {
            best_theta_at = k;
            ++found;
        }
    assert_int_equal(found, 1);
    put_f64(blob + best_theta_at, 1.5);
    fix_crc(blob, len);
    char msg[256];
    assert_int_equal(npgpe_validate_checkpoint(blob, len, msg, sizeof msg), NPGPE_ECORRUPT);
    assert_non_null(strstr(msg, "best"));
    free(blob);
    npgpe_destroy(h);
}

/* New bounds keep a best so far that lies inside them and forget one that
 * does not (a point outside the box is no longer a solution); either way the
 * handle saves and loads. */
static void test_new_bounds_forget_a_best_outside_them(void **state)
{
    (void)state;
    const double mu0[1] = {0.5}, sigma[1] = {0.3};
    for (int inside = 0; inside < 2; ++inside) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 1, mu0, sigma, 4, 3), NPGPE_OK);
        double theta[1], best[1], r;
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        assert_int_equal(npgpe_report_return(h, id, 1.0), NPGPE_OK);
        assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
        /* A box around the mean 0.5 that holds theta, or one that excludes it. */
        const double lo[1] = {inside ? fmin(theta[0], 0.5) : theta[0] < 0.5 ? (theta[0] + 0.5) / 2 : 0.0};
        const double hi[1] = {inside ? fmax(theta[0], 0.5) : theta[0] < 0.5 ? 1.0 : (theta[0] + 0.5) / 2};
        assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
        if (inside) {
            assert_int_equal(npgpe_get_best(h, best, &r), NPGPE_OK);
            assert_true(best[0] == theta[0] && r == 1.0);
        } else {
            assert_int_equal(npgpe_get_best(h, best, &r), NPGPE_ESTATE);
        }
        assert_int_equal(npgpe_evaluations(h), 1); /* the count of returns told stays */
        size_t len;
        unsigned char *blob = save(h, &len);
        npgpe *g = NULL;
        assert_int_equal(npgpe_load(&g, blob, len), NPGPE_OK);
        assert_int_equal(npgpe_get_best(g, best, &r), inside ? NPGPE_OK : NPGPE_ESTATE);
        /* The next return told is the best. */
        assert_int_equal(npgpe_sample(g, theta, &id), NPGPE_OK);
        assert_int_equal(npgpe_report_return(g, id, -5.0), NPGPE_OK);
        assert_int_equal(npgpe_get_best(g, best, &r), NPGPE_OK);
        assert_true(r == (inside ? 1.0 : -5.0));
        free(blob);
        npgpe_destroy(g);
        npgpe_destroy(h);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_settings_best_and_bounds_survive_save_and_load),
    cmocka_unit_test(test_a_version_1_blob_loads_with_default_settings),
    cmocka_unit_test(test_a_best_outside_the_bounds_is_corrupt),
    cmocka_unit_test(test_new_bounds_forget_a_best_outside_them),
)
