/* Sigma adaptation bounded by the statistics of the step: sigma narrows only
 * as far as its curvature estimate stays clear of its noise, adapting never
 * takes a bundled LQR run away from its optimum, sigma shaped by the
 * Hessian takes the shape of its inverse square root, and a stalled search
 * of exact returns restarts it at sigma0. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include "../test_main.h"
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <npgpe.h>
#include <npgpe_models.h>

#include "helpers.h"

typedef struct {
    gsl_rng *rng;
    double noise; /* sd of the additive return noise */
} noisy_bowl;

/* J(theta) = -|theta|^2 (Hessian -2 I, optimum 0) plus N(0, noise^2). */
static double noisy_bowl_return(const void *ctx, const double *theta)
{
    const noisy_bowl *b = ctx;
    return -(theta[0] * theta[0] + theta[1] * theta[1]) + gsl_ran_gaussian_ziggurat(b->rng, b->noise);
}

/* At the optimum of a noisy bowl the step is zero, so sigma would halve each
 * iteration. The score estimate of H_ii from N samples carries, from the
 * noise alone, the standard error s sqrt(E(z^2 - 1)^2 / N) / sigma^2 =
 * s sqrt(2 / N) / sigma^2, which reaches |H_ii| / 2 = 1 at
 * sigma_low = (2 s^2 / N)^(1/4). Sigma must narrow (the bowl's curvature is
 * known far better than that at sigma0) but never far below sigma_low. */
static void test_sigma_narrows_no_further_than_its_curvature_noise_allows(void **state)
{
    (void)state;
    const double mu0[2] = {0.0, 0.0}, sigma0[2] = {0.5, 0.5};
    const size_t batch = 400, per_estimate = batch / 2; /* double sampling */
    noisy_bowl b = {gsl_rng_alloc(gsl_rng_mt19937), 0.1};
    gsl_rng_set(b.rng, 11);
    const double sigma_low = pow(2.0 * b.noise * b.noise / (double)per_estimate, 0.25);
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma0, batch, 5), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
    double sigma[2], mu[2];
    for (int it = 0; it < 40; ++it) {
        assert_int_equal(run_batch(h, noisy_bowl_return, &b, NULL, NULL), NPGPE_OK);
        npgpe_get_sigma(h, sigma);
        npgpe_get_mean(h, mu);
        for (int i = 0; i < 2; ++i) {
            /* Half: the rule's step granularity, and the estimated standard
             * error's own noise (its relative sd is about 1/sqrt(N) = 7 %). */
            assert_true(sigma[i] >= 0.5 * sigma_low);
            assert_true(sigma[i] <= sigma0[i]);
            assert_true(fabs(mu[i]) < 0.5); /* the safeguard's radius, 20 sqrt(d) sigma, is far wider */
        }
    }
    for (int i = 0; i < 2; ++i)
        assert_true(sigma[i] < 0.5 * sigma0[i]);
    print_message("sigma %.4f %.4f, sigma_low %.4f\n", sigma[0], sigma[1], sigma_low);
    npgpe_destroy(h);
    gsl_rng_free(b.rng);
}

typedef struct {
    npgpe_lqr *lqr;
} lqr_ctx;

static double lqr_objective(const void *ctx, const double *theta)
{
    double r;
    npgpe_lqr_return(((const lqr_ctx *)ctx)->lqr, theta, &r);
    return r;
}

/* Episodes until every gain is within 0.01 of the optimum, or 0 if the
 * budget runs out; also the largest distance the mean took from it. */
static size_t lqr_episodes(const lqr_ctx *c, const double *star, int adapt, uint64_t seed, double *farthest)
{
    const double mu0[4] = {-0.1, 0.0, 0.0, -0.1}, sigma0[4] = {0.01, 0.01, 0.01, 0.01};
    const size_t batch = 200, budget = 150000;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 4, mu0, sigma0, batch, seed), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, adapt), NPGPE_OK);
    size_t episodes = 0, done = 0;
    *farthest = 0.0;
    while (!done && episodes < budget) {
        assert_int_equal(run_batch(h, lqr_objective, c, NULL, NULL), NPGPE_OK);
        episodes += batch;
        double mu[4], sigma[4], worst = 0.0;
        npgpe_get_mean(h, mu);
        npgpe_get_sigma(h, sigma);
        for (int i = 0; i < 4; ++i) {
            worst = fmax(worst, fabs(mu[i] - star[i]));
            assert_true(sigma[i] <= sigma0[i]);
        }
        *farthest = fmax(*farthest, worst);
        if (worst < 0.01)
            done = episodes;
    }
    npgpe_destroy(h);
    return done;
}

/* The coupled, slightly unstable 2x2 system on which adapting sigma by the
 * step length alone (sigma doubling after each long step) diverged in up to
 * 13 of 20 runs. Adapted, every seed still converges, the mean never goes
 * farther from the optimum than it started, and the seeds together need no
 * more episodes than with a fixed sigma: narrowing is refused while the
 * curvature estimate cannot bear it, which is where it cost episodes. */
static void test_sigma_adaptation_never_worse_on_the_2x2_lqr(void **state)
{
    (void)state;
    const double A[4] = {1.0, 0.2, -0.1, 0.9}, B[4] = {1.0, 0.0, 0.3, 1.0}, Q[4] = {1, 0, 0, 1},
                 R[4] = {1, 0, 0, 1}, x0[2] = {10.0, -5.0};
    lqr_ctx c;
    assert_int_equal(npgpe_lqr_create(&c.lqr, 2, 2, A, B, Q, R, x0, 0.95, 30), NPGPE_OK);
    double star[4];
    assert_int_equal(npgpe_lqr_optimal_gain(c.lqr, star), NPGPE_OK);
    double start = 0.0;
    const double mu0[4] = {-0.1, 0.0, 0.0, -0.1};
    for (int i = 0; i < 4; ++i)
        start = fmax(start, fabs(mu0[i] - star[i]));
    size_t fixed = 0, adapted = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
        double far_fixed, far_adapted;
        const size_t ef = lqr_episodes(&c, star, 0, seed, &far_fixed);
        const size_t ea = lqr_episodes(&c, star, 1, seed, &far_adapted);
        print_message("seed %d: fixed sigma %zu episodes, adapted %zu (farthest %.3f, %.3f)\n", (int)seed,
                      ef, ea, far_fixed, far_adapted);
        assert_true(ef > 0 && ea > 0);
        assert_true(far_adapted <= start);
        fixed += ef;
        adapted += ea;
    }
    assert_true(adapted <= fixed);
    npgpe_lqr_destroy(c.lqr);
}

typedef struct {
    gsl_rng *rng; /* NULL: no noise */
    double level, noise;
} flat_ctx;

/* A constant return, plus N(0, noise^2) if rng is set: nothing to find. */
static double flat_return(const void *ctx, const double *theta)
{
    (void)theta;
    const flat_ctx *f = ctx;
    return f->level + (f->rng ? gsl_ran_gaussian_ziggurat(f->rng, f->noise) : 0.0);
}

/* Under noise a batch that carried no information widens sigma: on a
 * constant objective with noise every gradient is noise, so most batches
 * carry none, and after each such iteration sigma_i is exactly
 * min(2 sigma_i, 10 sigma0_i) of the one before; no iteration takes it beyond
 * 10 sigma0_i. With exact returns the same batches (all returns equal) leave
 * sigma within sigma0: the widening needs a positive noise estimate. */
static void test_a_batch_without_information_widens_sigma_under_noise(void **state)
{
    (void)state;
    const double mu0[2] = {1.0, -2.0}, sigma0[2] = {0.1, 0.3};
    flat_ctx f = {gsl_rng_alloc(gsl_rng_mt19937), 5.0, 1.0};
    const flat_ctx exact = {NULL, 5.0, 0.0};
    gsl_rng_set(f.rng, 21);
    for (int noisy = 1; noisy >= 0; --noisy) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create_recommended(&h, 2, mu0, sigma0, 3), NPGPE_OK);
        double before[2], after[2];
        size_t widened = 0;
        for (int it = 0; it < 60; ++it) {
            assert_int_equal(npgpe_get_sigma(h, before), NPGPE_OK);
            run_iteration(h, flat_return, noisy ? &f : &exact);
            unsigned flags = 0;
            double sd = 0.0;
            assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
            if (npgpe_get_noise_estimate(h, &sd) != NPGPE_OK) /* no overdetermined fit yet */
                sd = 0.0;
            assert_int_equal(npgpe_get_sigma(h, after), NPGPE_OK);
            for (int i = 0; i < 2; ++i) {
                assert_true(after[i] <= (noisy ? 10.0 : 1.0) * sigma0[i]);
                if (noisy && (flags & NPGPE_FLAG_NO_INFORMATION) && sd > 0.0)
                    assert_true(after[i] == fmin(2.0 * before[i], 10.0 * sigma0[i]));
            }
            widened += after[0] > before[0] && (flags & NPGPE_FLAG_NO_INFORMATION);
        }
        print_message("%s: %zu iterations widened sigma\n", noisy ? "noisy" : "exact", widened);
        if (noisy)
            assert_true(widened >= 3); /* sigma0 to 10 sigma0 takes four doublings */
        else
            assert_int_equal(widened, 0);
        npgpe_destroy(h);
    }
    gsl_rng_free(f.rng);
}

/* J(theta) = -|theta - (1, 1)|^2, exact. */
static double bowl_return(const void *ctx, const double *theta)
{
    (void)ctx;
    return -(theta[0] - 1.0) * (theta[0] - 1.0) - (theta[1] - 1.0) * (theta[1] - 1.0);
}

/* A local search of exact returns that has stalled restarts sigma at sigma0
 * (core/stall_restart.hpp). At the bowl's optimum every later search is
 * rejected, so sigma halves down to its lower bound, 1e-3 sigma0 (ten
 * halvings, each an iteration without a new best); the next rejected
 * search there, five such iterations having passed, restarts it at sigma0
 * exactly, and from then on the rejected searches leave it there, but for
 * the end of each stage: 20 iterations after the restart, and 20 after
 * that, none of which found a new best, each halve it, so that k stages on
 * it is sigma0 / 2^k exactly. The mean never leaves the optimum: a
 * rejected search does not move it. */
static void test_a_stalled_search_of_exact_returns_restarts_sigma_at_sigma0(void **state)
{
    (void)state;
    const double mu0[2] = {1.2, 0.9}, sigma0[2] = {0.1, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, 2, mu0, sigma0, 5), NPGPE_OK);
    size_t at_floor = 0, restarted = 0; /* iterations, 0: not yet */
    double sigma[2], mu[2];
    while (npgpe_iteration(h) < 60) {
        run_iteration(h, bowl_return, NULL);
        assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
        const int floor = fabs(sigma[0] / (1e-3 * sigma0[0]) - 1.0) < 1e-9 &&
                          fabs(sigma[1] / (1e-3 * sigma0[1]) - 1.0) < 1e-9;
        const int wide = sigma[0] == sigma0[0] && sigma[1] == sigma0[1];
        if (floor && !at_floor)
            at_floor = npgpe_iteration(h);
        if (restarted) { /* rejected searches no longer halve it; the stages do */
            const double k = (double)((npgpe_iteration(h) - restarted) / 20);
            assert_true(sigma[0] == ldexp(sigma0[0], -(int)k) && sigma[1] == ldexp(sigma0[1], -(int)k));
        } else if (at_floor && wide)
            restarted = npgpe_iteration(h);
    }
    print_message("sigma at its lower bound at iteration %zu, restarted at %zu\n", at_floor, restarted);
    assert_true(at_floor >= 10 && restarted == at_floor + 1);
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    assert_true(fabs(mu[0] - 1.0) < 1e-6 && fabs(mu[1] - 1.0) < 1e-6);
    npgpe_destroy(h);
}

/* Rastrigin's function, negated: J = -sum_i (theta_i^2 + 10 (1 - cos(2 pi
 * theta_i))), exact; a local maximum near each integer point, the global
 * one at 0 (J = 0). */
static double rastrigin_return(const void *ctx, const double *theta)
{
    (void)ctx;
    double j = 0.0;
    for (int i = 0; i < 2; ++i)
        j -= theta[i] * theta[i] + 10.0 * (1.0 - cos(6.283185307179586 * theta[i]));
    return j;
}

/* After the stall restart a search that ends with a better return told at a
 * sample than at the mean moves the mean to that sample
 * (NPGPE_FLAG_MOVED_TO_BEST, core/stall_restart.hpp). Rastrigin's function
 * from mu0 = (2.2, 1.8): the local search stalls in a local maximum (without
 * bounds the one near (2, 4), J = -19.90), restarts, and the samples find
 * better maxima nearer 0. Every iteration that moves so leaves the mean at
 * npgpe_get_best's theta (the same bits without bounds; within rounding
 * with bounds, whose map takes the unmapped point back), and the return at
 * the mean (computed here) never falls from one iteration to the next, so
 * that the run ends above the return it had before its first move. */
static void expect_moves_to_the_best_sample(const double *lower, const double *upper)
{
    const double mu0[2] = {2.2, 1.8}, sigma0[2] = {0.3, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, 2, mu0, sigma0, 3), NPGPE_OK);
    if (lower)
        assert_int_equal(npgpe_set_bounds(h, lower, upper), NPGPE_OK);
    const double tol = lower ? 1e-12 : 0.0;
    double mu[2], best[2], best_return = 0.0, at_mean = -INFINITY, before = -INFINITY;
    size_t moves = 0, first = 0;
    unsigned flags = 0;
    while (npgpe_iteration(h) < 400) {
        run_iteration(h, rastrigin_return, NULL);
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        const double j = rastrigin_return(NULL, mu);
        assert_true(j >= at_mean - tol);
        assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
        if (!moves)
            before = at_mean;
        at_mean = j;
        if (flags & NPGPE_FLAG_MOVED_TO_BEST) {
            assert_int_equal(npgpe_get_best(h, best, &best_return), NPGPE_OK);
            for (int i = 0; i < 2; ++i)
                assert_true(fabs(mu[i] - best[i]) <= tol);
            assert_true(fabs(j - best_return) <= tol * 100.0);
            if (!moves++)
                first = npgpe_iteration(h);
        }
    }
    print_message("%s: %zu moves to the best sample, the first at iteration %zu from J = %g; J at the mean %g\n",
                  lower ? "bounds" : "no bounds", moves, first, before, at_mean);
    assert_true(moves >= 1 && at_mean > before);
    npgpe_destroy(h);
}

static void test_a_restarted_search_moves_the_mean_to_the_best_sample(void **state)
{
    (void)state;
    const double lower[2] = {-1.0, -1.0}, upper[2] = {2.5, 2.5};
    expect_moves_to_the_best_sample(NULL, NULL);
    expect_moves_to_the_best_sample(lower, upper);
}

/* The restart's rules act only while sigma is adapted. Rastrigin's function
 * as above, seed 5: sigma adaptation is switched off at the restart (the
 * first iteration that leaves sigma at sigma0 after it was below 1e-2
 * sigma0), and from then on sigma stays at sigma0 and the mean moves to no
 * sample. (In this run, samples at sigma0 told better returns than the
 * mean's after the restart: a move that ignored the switch moved there
 * twice.) */
static void test_the_mean_moves_to_no_sample_once_sigma_adaptation_is_off(void **state)
{
    (void)state;
    const double mu0[2] = {2.2, 1.8}, sigma0[2] = {0.3, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, 2, mu0, sigma0, 5), NPGPE_OK);
    double sigma[2];
    int narrowed = 0, off = 0;
    unsigned flags = 0;
    while (npgpe_iteration(h) < 400) {
        run_iteration(h, rastrigin_return, NULL);
        assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
        assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
        if (off) {
            assert_false(flags & NPGPE_FLAG_MOVED_TO_BEST);
            assert_true(sigma[0] == sigma0[0] && sigma[1] == sigma0[1]);
        } else if (sigma[0] < 1e-2 * sigma0[0]) {
            narrowed = 1;
        } else if (narrowed && sigma[0] == sigma0[0] && sigma[1] == sigma0[1]) {
            assert_int_equal(npgpe_set_sigma_adaptation(h, 0), NPGPE_OK);
            off = (int)npgpe_iteration(h);
        }
    }
    print_message("sigma adaptation off at the restart, iteration %d\n", off);
    assert_true(off > 0);
    npgpe_destroy(h);
}

/* J = -(theta_0 - 1)^2 - 100 (theta_1 - 1)^2, exact: H = diag(-2, -200). */
static double scaled_bowl_return(const void *ctx, const double *theta)
{
    (void)ctx;
    return -(theta[0] - 1.0) * (theta[0] - 1.0) - 100.0 * (theta[1] - 1.0) * (theta[1] - 1.0);
}

/* Sigma shaped by the Hessian (npgpe_set_sigma_shape, here on the
 * recommended handle) takes the shape sigma_i proportional to |H_ii|^(-1/2):
 * from sigma0 = (0.5, 0.5) the ratio sigma_0 / sigma_1 approaches
 * sqrt(200 / 2) = 10 from below, the distance of its log to log 10 halving
 * with each step that shapes it, and never passes it; unshaped, the ratio
 * stays 1. Either way the mean reaches the optimum. */
static void test_sigma_shaped_by_the_hessian_takes_its_inverse_square_root(void **state)
{
    (void)state;
    const double mu0[2] = {3.0, -2.0}, sigma0[2] = {0.5, 0.5};
    for (int shaped = 1; shaped >= 0; --shaped) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create_recommended(&h, 2, mu0, sigma0, 9), NPGPE_OK);
        double on = -1.0;
        assert_int_equal(npgpe_get_option(h, NPGPE_OPTION_SIGMA_SHAPE, &on), NPGPE_OK);
        assert_true(on == 0.0); /* off in the recommended handle */
        assert_int_equal(npgpe_set_sigma_shape(h, shaped), NPGPE_OK);
        double sigma[2], mu[2], largest = 0.0;
        while (npgpe_iteration(h) < 20) {
            run_iteration(h, scaled_bowl_return, NULL);
            assert_int_equal(npgpe_get_sigma(h, sigma), NPGPE_OK);
            const double ratio = sigma[0] / sigma[1];
            if (shaped)
                assert_true(ratio >= 1.0 && ratio <= 10.0 * (1.0 + 1e-9));
            else
                assert_true(ratio == 1.0);
            largest = fmax(largest, ratio);
            for (int i = 0; i < 2; ++i)
                assert_true(sigma[i] <= 100.0 * sigma0[i] && sigma[i] >= 1e-3 * sigma0[i]);
        }
        /* 10^(1 - 2^-k) after k shaping steps, 9.82 after 7; the narrowing
         * of sigma as the mean converges then takes sigma_1 to its lower
         * bound, 1e-3 sigma0, where the ratio can only fall. */
        if (shaped)
            assert_true(largest >= 9.8);
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        assert_true(fabs(mu[0] - 1.0) < 1e-6 && fabs(mu[1] - 1.0) < 1e-6);
        print_message("%s: largest ratio %.4f\n", shaped ? "shaped" : "unshaped", largest);
        npgpe_destroy(h);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_sigma_narrows_no_further_than_its_curvature_noise_allows),
    cmocka_unit_test(test_a_batch_without_information_widens_sigma_under_noise),
    cmocka_unit_test(test_sigma_adaptation_never_worse_on_the_2x2_lqr),
    cmocka_unit_test(test_sigma_shaped_by_the_hessian_takes_its_inverse_square_root),
    cmocka_unit_test(test_a_stalled_search_of_exact_returns_restarts_sigma_at_sigma0),
    cmocka_unit_test(test_a_restarted_search_moves_the_mean_to_the_best_sample),
    cmocka_unit_test(test_the_mean_moves_to_no_sample_once_sigma_adaptation_is_off),
)
