/* Model misfit is not noise. On a deterministic objective that is not
 * quadratic the least-squares fits of the recommended handle have residuals,
 * the misfit of the quadratic model; repeated returns of one candidate tell
 * that the returns themselves carry no noise. The handle must then report a
 * noise of exactly zero, give its estimates zero standard errors (nothing
 * of the misfit is left to shorten steps or floor curvatures) and never
 * evaluate a candidate more than twice. With noise of a known sd added to
 * the same objective the estimate must come out near that sd, the misfit
 * excluded. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "helpers.h"

#define D 2

/* -sum cosh(2 (theta_i - a_i)): its quartic and higher terms are what a
 * quadratic model cannot fit. Maximum at a = (0.4, -0.3). */
static double cosh_value(const double *theta)
{
    static const double a[D] = {0.4, -0.3};
    double s = 0;
    for (int i = 0; i < D; ++i)
        s += cosh(2.0 * (theta[i] - a[i]));
    return -s;
}

typedef struct {
    gsl_rng *rng; /* NULL: deterministic */
    double sd;
} noisy;

static double cosh_objective(const void *ctx, const double *theta)
{
    const noisy *n = ctx;
    return cosh_value(theta) + (n->rng ? gsl_ran_gaussian(n->rng, n->sd) : 0.0);
}

static npgpe *cosh_handle(uint64_t seed)
{
    const double mu0[D] = {-0.6, 0.5}, sigma[D] = {0.4, 0.4};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, D, mu0, sigma, seed), NPGPE_OK);
    return h;
}

static int all_zero(const double *v, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (v[i] != 0.0)
            return 0;
    return 1;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Deterministic: once the noise estimate exists it is 0; every later step
 * from a least-squares fit (finite standard errors) has standard errors 0;
 * and no phase asks more than a batch or two evaluations of each of the
 * line search's (at most two) candidates. */
static void test_deterministic_misfit_is_no_noise(void **state)
{
    (void)state;
    const noisy none = {NULL, 0.0};
    for (uint64_t seed = 1; seed <= 5; ++seed) {
        npgpe *h = cosh_handle(seed);
        const size_t most = npgpe_batch_size(h) > 4 ? npgpe_batch_size(h) : 4;
        size_t fitted = 0;
        int noiseless = 0; /* the noise estimate was 0 before the iteration */
        for (int it = 0; it < 25; ++it) {
            const size_t start = npgpe_iteration(h);
            while (npgpe_iteration(h) == start) {
                assert_true(npgpe_asks_left(h) <= most);
                assert_int_equal(run_phase(h, cosh_objective, &none, NULL), NPGPE_OK);
            }
            double sd = -1, gse[D], hse[D * D];
            if (npgpe_get_noise_estimate(h, &sd) != NPGPE_OK)
                continue; /* no least-squares fit yet */
            assert_true(sd == 0.0);
            assert_int_equal(npgpe_get_gradient_stderr(h, gse), NPGPE_OK);
            assert_int_equal(npgpe_get_hessian_stderr(h, hse), NPGPE_OK);
            if (noiseless && all_finite(gse, D) && all_finite(hse, D * D)) {
                ++fitted;
                assert_true(all_zero(gse, D));
                assert_true(all_zero(hse, D * D));
            }
            noiseless = 1;
        }
        assert_true(fitted > 0);
        npgpe_destroy(h);
    }
}

/* Noise of sd 0.05, where at mu0 and sigma0 the misfit alone leaves the
 * least-squares quadratic residuals of sd 1.27 (a fit to 4000 samples there,
 * computed apart): an estimate from residuals would be far off. The estimate
 * pools the replicates of the candidates with weight 0.9 per candidate of
 * age: with one degree of freedom each (m >= 2 returns per candidate) that is
 * at least (1/0.1)^2 / (1/0.19) = 19 effective degrees of freedom, a
 * relative sd of s of at most 1/sqrt(2 * 19) = 0.16. Over 12 seeds the mean
 * ratio s / sd has a relative sd of at most 0.047: it must lie within 4 of
 * those (0.19) of 1. */
static void test_noisy_estimate_is_the_noise_alone(void **state)
{
    (void)state;
    const double sd = 0.05;
    const int seeds = 12;
    double sum = 0;
    for (uint64_t seed = 1; seed <= (uint64_t)seeds; ++seed) {
        noisy n = {gsl_rng_alloc(gsl_rng_mt19937), sd};
        gsl_rng_set(n.rng, 100 + seed);
        npgpe *h = cosh_handle(seed);
        for (int it = 0; it < 40; ++it)
            run_iteration(h, cosh_objective, &n);
        double s = -1;
        assert_int_equal(npgpe_get_noise_estimate(h, &s), NPGPE_OK);
        print_message("seed %d: noise estimate %.4g (true %.4g)\n", (int)seed, s, sd);
        sum += s / sd;
        npgpe_destroy(h);
        gsl_rng_free(n.rng);
    }
    const double mean = sum / seeds;
    print_message("mean ratio %.4f\n", mean);
    assert_true(fabs(mean - 1.0) < 0.19);
}

/* Batch sizes. Exact returns, once a repeated candidate has shown them
 * exact, need no averaging and the ring holds the rest of the fit: each
 * later batch is one sample, antithetic sampling or not. With noise, or with
 * double sampling (which splits a batch into halves), every batch stays
 * npgpe_batch_size. A checkpoint taken with a batch's one sample asked and
 * untold resumes it: the loaded handle asks nothing more and, told the same
 * return, takes the same step. */
static void test_exact_returns_shrink_the_batch_to_one_sample(void **state)
{
    (void)state;
    static unsigned char blob[1 << 16];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 5);
    for (int variant = 0; variant < 3; ++variant) {
        const int with_noise = variant == 1, halves = variant == 2;
        const noisy n = {with_noise ? rng : NULL, 0.05};
        npgpe *h = cosh_handle(3);
        if (halves)
            assert_int_equal(npgpe_set_double_sampling(h, 1), NPGPE_OK);
        const size_t batch = npgpe_batch_size(h);
        assert_int_equal(batch, 4);
        size_t singles = 0, full = 0, iteration = 0;
        int resumed = 0;
        for (int phase = 0; phase < 200; ++phase) {
            const size_t asks = npgpe_asks_left(h);
            if (npgpe_iteration(h) != iteration || phase == 0) { /* a batch starts */
                iteration = npgpe_iteration(h);
                double sd = -1.0;
                const int known = npgpe_get_noise_estimate(h, &sd) == NPGPE_OK;
                if (asks == 1) {
                    ++singles;
                    assert_true(known && sd == 0.0); /* only exact returns shrink it */
                } else {
                    assert_int_equal(asks, batch);
                    ++full;
                }
                if (asks == 1 && !resumed) { /* save with the sample asked, untold */
                    double theta[D], mean_h[D], mean_g[D];
                    uint64_t id;
                    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                    size_t len = 0;
                    assert_int_equal(npgpe_save(h, blob, sizeof blob, &len), NPGPE_OK);
                    npgpe *g = NULL;
                    assert_int_equal(npgpe_load(&g, blob, len), NPGPE_OK);
                    assert_int_equal(npgpe_asks_left(g), 0);
                    const double r = cosh_objective(&n, theta);
                    assert_int_equal(npgpe_report_return(h, id, r), NPGPE_OK);
                    assert_int_equal(npgpe_report_return(g, id, r), NPGPE_OK);
                    assert_int_equal(npgpe_step(h), npgpe_step(g));
                    assert_int_equal(npgpe_get_mean(h, mean_h), NPGPE_OK);
                    assert_int_equal(npgpe_get_mean(g, mean_g), NPGPE_OK);
                    assert_true(mean_h[0] == mean_g[0] && mean_h[1] == mean_g[1]);
                    assert_int_equal(npgpe_asks_left(h), npgpe_asks_left(g));
                    npgpe_destroy(g);
                    resumed = 1;
                    continue;
                }
            }
            assert_int_equal(run_phase(h, cosh_objective, &n, NULL), NPGPE_OK);
        }
        if (with_noise || halves)
            assert_true(singles == 0 && full > 10);
        else
            assert_true(singles > 10 && resumed); /* and the first batches full, before the repeats */
        if (variant == 0)
            assert_true(full >= 1);
        npgpe_destroy(h);
    }
    gsl_rng_free(rng);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_deterministic_misfit_is_no_noise),
    cmocka_unit_test(test_noisy_estimate_is_the_noise_alone),
    cmocka_unit_test(test_exact_returns_shrink_the_batch_to_one_sample),
)
