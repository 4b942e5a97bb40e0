/* The C API contract of include/npgpe.h: reproducibility, the documented
 * generator, out-of-order telling, batch calls. Every misuse and its status
 * is tests/reliability/test_misuse.c's, returns of any magnitude
 * tests/reliability/test_return_magnitudes.c's. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "helpers.h"

static npgpe *newton3(size_t batch, uint64_t seed)
{
    const double mu0[3] = {0.1, -0.2, 0.3}, sigma[3] = {0.1, 0.2, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 3, mu0, sigma, batch, seed), NPGPE_OK);
    return h;
}

static void assert_failed_with_message(npgpe *h, npgpe_status got, npgpe_status want)
{
    assert_int_equal(got, want);
    assert_true(strlen(npgpe_last_error(h)) > 0);
}

/* The same seed draws the same samples and walks the same trajectory; another
 * seed does not. */
static void test_same_seed_same_trajectory(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    static double ta[40 * 3], tc[40 * 3];
    for (npgpe_method m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m) {
        const double mu0[3] = {0.5, 0.5, 0.5}, sigma[3] = {0.1, 0.1, 0.1};
        npgpe *a, *b, *c;
        assert_int_equal(npgpe_create(&a, m, 3, mu0, sigma, 40, 42), NPGPE_OK);
        assert_int_equal(npgpe_create(&b, m, 3, mu0, sigma, 40, 42), NPGPE_OK);
        assert_same_run(a, b, quadratic_objective, &q, 5);
        npgpe_destroy(a);
        npgpe_destroy(b);
        assert_int_equal(npgpe_create(&a, m, 3, mu0, sigma, 40, 42), NPGPE_OK);
        assert_int_equal(npgpe_create(&c, m, 3, mu0, sigma, 40, 43), NPGPE_OK);
        assert_int_equal(run_batch(a, quadratic_objective, &q, ta, NULL), NPGPE_OK);
        assert_int_equal(run_batch(c, quadratic_objective, &q, tc, NULL), NPGPE_OK);
        assert_memory_not_equal(ta, tc, sizeof ta);
        npgpe_destroy(a);
        npgpe_destroy(c);
    }
}

/* The draws are GSL's mt19937, seeded with the 64-bit seed folded to
 * (seed ^ seed >> 32) mod 2^32, through GSL's ziggurat sampler, as the header
 * documents: drawn here from GSL directly, the same numbers must come out, so
 * any platform with GSL reproduces a run. theta = mu + sigma z. */
static void test_draws_are_gsl_mt19937_ziggurat(void **state)
{
    (void)state;
    const uint64_t seed = 0x123456789abcdefULL;
    const double mu0[2] = {1.0, -2.0}, sigma[2] = {0.5, 3.0};
    npgpe *h;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, 2, mu0, sigma, 10, seed), NPGPE_OK);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, (unsigned long)((seed ^ (seed >> 32)) & 0xffffffffu));
    for (int k = 0; k < 10; ++k) {
        double theta[2];
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        for (int i = 0; i < 2; ++i)
            assert_true(theta[i] == mu0[i] + sigma[i] * gsl_ran_gaussian_ziggurat(r, 1.0));
    }
    gsl_rng_free(r);
    npgpe_destroy(h);
}

/* Returns told in reverse order give the same step as in ask order (up to
 * the rounding of a different summation order). */
static void test_out_of_order_tell(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    for (int anti = 0; anti <= 1; ++anti) {
        npgpe *a = newton3(64, 9), *b = newton3(64, 9);
        npgpe_set_antithetic(a, anti);
        npgpe_set_antithetic(b, anti);
        assert_int_equal(run_batch(a, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        double thetas[64][3], rets[64];
        uint64_t ids[64];
        for (int k = 0; k < 64; ++k) {
            assert_int_equal(npgpe_sample(b, thetas[k], &ids[k]), NPGPE_OK);
            rets[k] = quadratic_value(&q, thetas[k]);
        }
        assert_int_equal(npgpe_pending(b), 64);
        for (int k = 63; k >= 0; --k)
            assert_int_equal(npgpe_report_return(b, ids[k], rets[k]), NPGPE_OK);
        assert_int_equal(npgpe_pending(b), 0);
        assert_int_equal(npgpe_step(b), NPGPE_OK);
        double ma[3], mb[3];
        npgpe_get_mean(a, ma);
        npgpe_get_mean(b, mb);
        for (int i = 0; i < 3; ++i)
            assert_true(fabs(ma[i] - mb[i]) <= 1e-12 * (1.0 + fabs(ma[i])));
        npgpe_destroy(a);
        npgpe_destroy(b);
    }
}

/* Noisy returns for the test below: the quadratic plus a uniform deviate of
 * sd 0.01 * sqrt(1/3) drawn from the ask's sequence number. */
static double noisy_return(const quadratic *q, const double *theta, uint64_t k)
{
    uint64_t x = k * 0x9E3779B97F4A7C15ull + 1;
    x ^= x >> 31;
    x *= 0xBF58476D1CE4E5B9ull;
    x ^= x >> 29;
    return quadratic_value(q, theta) + 0.01 * ((double)(x >> 11) / 9007199254740992.0 * 2.0 - 1.0);
}

/* One phase, its returns told in ask order or in reverse; returns the step's status. */
static npgpe_status noisy_phase(npgpe *h, const quadratic *q, uint64_t *asked, int reverse)
{
    double thetas[64][3], rets[64];
    uint64_t ids[64];
    const size_t n = npgpe_asks_left(h);
    assert_true(n > 0 && n <= 64);
    for (size_t k = 0; k < n; ++k) {
        assert_int_equal(npgpe_sample(h, thetas[k], &ids[k]), NPGPE_OK);
        rets[k] = noisy_return(q, thetas[k], (*asked)++);
    }
    for (size_t j = 0; j < n; ++j) {
        const size_t k = reverse ? n - 1 - j : j;
        assert_int_equal(npgpe_report_return(h, ids[k], rets[k]), NPGPE_OK);
    }
    return npgpe_step(h);
}

/* A line search's repeated candidate evaluations told in reverse order give
 * the candidates the means and spreads of ask order: the same steps, the
 * same noise estimate, also across a checkpoint taken between the returns
 * of a candidate. */
static void test_out_of_order_candidate_returns(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    npgpe *h[2];
    uint64_t asked[2] = {0, 0};
    for (int r = 0; r < 2; ++r) {
        h[r] = newton3(64, 13);
        assert_int_equal(npgpe_set_step_control(h[r], NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
        assert_int_equal(npgpe_set_candidate_evaluations(h[r], 4), NPGPE_OK);
    }
    int candidate_phases = 0;
    for (int phase = 0; phase < 30; ++phase) {
        if (npgpe_asks_left(h[0]) == 4) { /* a candidate's phase: reload the reversed handle halfway */
            ++candidate_phases;
            double theta[3];
            uint64_t ids[2];
            double rets[2];
            for (int k = 0; k < 2; ++k) {
                assert_int_equal(npgpe_sample(h[1], theta, &ids[k]), NPGPE_OK);
                rets[k] = noisy_return(&q, theta, asked[1]++);
            }
            assert_int_equal(npgpe_report_return(h[1], ids[1], rets[1]), NPGPE_OK);
            unsigned char blob[1 << 16];
            size_t len = 0;
            assert_int_equal(npgpe_save(h[1], blob, sizeof blob, &len), NPGPE_OK);
            npgpe_destroy(h[1]);
            h[1] = NULL;
            assert_int_equal(npgpe_load(&h[1], blob, len), NPGPE_OK);
            assert_int_equal(npgpe_report_return(h[1], ids[0], rets[0]), NPGPE_OK);
            double thetas[2][3], more[2];
            uint64_t rest[2];
            for (int k = 0; k < 2; ++k) {
                assert_int_equal(npgpe_sample(h[1], thetas[k], &rest[k]), NPGPE_OK);
                more[k] = noisy_return(&q, thetas[k], asked[1]++);
            }
            for (int k = 1; k >= 0; --k)
                assert_int_equal(npgpe_report_return(h[1], rest[k], more[k]), NPGPE_OK);
            assert_int_equal(npgpe_step(h[1]), NPGPE_OK);
        } else {
            assert_int_equal(noisy_phase(h[1], &q, &asked[1], 1), NPGPE_OK);
        }
        assert_int_equal(noisy_phase(h[0], &q, &asked[0], 0), NPGPE_OK);
        assert_int_equal(npgpe_iteration(h[0]), npgpe_iteration(h[1]));
        double ma[3], mb[3], na, nb;
        npgpe_get_mean(h[0], ma);
        npgpe_get_mean(h[1], mb);
        for (int i = 0; i < 3; ++i)
            assert_true(fabs(ma[i] - mb[i]) <= 1e-9 * (1.0 + fabs(ma[i])));
        assert_int_equal(npgpe_get_noise_estimate(h[0], &na), npgpe_get_noise_estimate(h[1], &nb));
        if (npgpe_get_noise_estimate(h[0], &na) == NPGPE_OK)
            assert_true(fabs(na - nb) <= 1e-9 * na);
    }
    assert_true(candidate_phases >= 5);
    npgpe_destroy(h[0]);
    npgpe_destroy(h[1]);
}

/* Every status has its own description and anything else is "unknown status",
 * as the header documents; that each misuse gives its status is
 * tests/reliability/test_misuse.c's. */
static void test_every_status_has_its_own_description(void **state)
{
    (void)state;
    const npgpe_status all[] = {NPGPE_OK, NPGPE_EINVAL, NPGPE_ESTATE, NPGPE_ENOMEM, NPGPE_ENUMERIC,
                                NPGPE_EUNKNOWN_ID, NPGPE_ECORRUPT, NPGPE_EINTERNAL};
    const size_t n = sizeof all / sizeof all[0];
    for (size_t i = 0; i < n; ++i) {
        assert_string_not_equal(npgpe_status_string(all[i]), "unknown status");
        for (size_t j = 0; j < i; ++j)
            assert_string_not_equal(npgpe_status_string(all[i]), npgpe_status_string(all[j]));
    }
    assert_string_equal(npgpe_status_string((npgpe_status)-42), "unknown status");
}

/* The batch calls draw what single calls draw and either fully succeed or
 * change nothing. */
static void test_batch_calls_are_all_or_nothing(void **state)
{
    (void)state;
    quadratic q = quadratic_make(3);
    npgpe *a = newton3(8, 21), *b = newton3(8, 21);
    double ta[8][3], tb[8][3], rets[8];
    uint64_t ia[8], ib[8];
    for (int k = 0; k < 8; ++k)
        assert_int_equal(npgpe_sample(a, ta[k], &ia[k]), NPGPE_OK);
    assert_failed_with_message(b, npgpe_sample_batch(b, 9, &tb[0][0], ib), NPGPE_ESTATE);
    assert_int_equal(npgpe_pending(b), 0);
    assert_int_equal(npgpe_sample_batch(b, 8, &tb[0][0], ib), NPGPE_OK);
    assert_memory_equal(ta, tb, sizeof ta);
    assert_memory_equal(ia, ib, sizeof ia);
    for (int k = 0; k < 8; ++k)
        rets[k] = quadratic_value(&q, tb[k]);

    uint64_t dup[3] = {ib[0], ib[1], ib[0]};
    assert_failed_with_message(b, npgpe_report_batch(b, 3, dup, rets), NPGPE_EUNKNOWN_ID);
    double with_nan[3] = {rets[0], NAN, rets[2]};
    assert_failed_with_message(b, npgpe_report_batch(b, 3, ib, with_nan), NPGPE_ENUMERIC);
    assert_int_equal(npgpe_pending(b), 8);
    assert_failed_with_message(b, npgpe_step(b), NPGPE_ESTATE);
    assert_int_equal(npgpe_report_batch(b, 8, ib, rets), NPGPE_OK);
    assert_int_equal(npgpe_pending(b), 0);
    for (int k = 0; k < 8; ++k)
        assert_int_equal(npgpe_report_return(a, ia[k], rets[k]), NPGPE_OK);
    assert_int_equal(npgpe_step(a), NPGPE_OK);
    assert_int_equal(npgpe_step(b), NPGPE_OK);
    assert_same_mean(a, b);
    npgpe_destroy(a);
    npgpe_destroy(b);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_same_seed_same_trajectory),
    cmocka_unit_test(test_draws_are_gsl_mt19937_ziggurat),
    cmocka_unit_test(test_out_of_order_tell),
    cmocka_unit_test(test_out_of_order_candidate_returns),
    cmocka_unit_test(test_every_status_has_its_own_description),
    cmocka_unit_test(test_batch_calls_are_all_or_nothing),
)
