/* After npgpe_create and the setters, the ask/tell/step loop, the getters and
 * npgpe_save allocate nothing, for every method and option, on the success
 * and the failure paths alike; and an allocation that fails in create,
 * set_max_pending or load is NPGPE_ENOMEM that leaks nothing and changes
 * nothing. Every heap call of the process is counted (alloc_counter.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include <npgpe.h>

#include "sampling_options.h"

#include "alloc_counter.h"

#define ITERATIONS 1000
#define MAX_DIM 4
#define MAX_BATCH 8
#define SAVE_CAP (1 << 16)

typedef struct {
    npgpe_method method;
    size_t dim, batch, max_pending; /* max_pending 0: the default */
    npgpe_baseline grad_baseline, hess_baseline;
    int double_sampling, antithetic;
} config;

static unsigned char save_buf[SAVE_CAP];

/* 5 - q / (1 + q / 100), q = sum (i+1) (theta_i - 1)^2, times `scale`:
 * quadratic near its peak and bounded, so that returns stay finite however
 * far a tiny batch's Newton step throws the mean. */
static double objective(const double *theta, size_t dim, double scale)
{
    double q = 0.0;
    for (size_t i = 0; i < dim; ++i)
        q += (double)(i + 1) * (theta[i] - 1.0) * (theta[i] - 1.0);
    return scale * (5.0 - q / (1.0 + q / 100.0));
}

static void read_everything(const npgpe *h, size_t dim)
{
    double v[MAX_DIM * MAX_DIM], b1, b2;
    int modified;
    size_t needed = 0;
    assert_int_equal(npgpe_get_mean(h, v), NPGPE_OK);
    assert_int_equal(npgpe_get_average_mean(h, v), NPGPE_OK);
    assert_int_equal(npgpe_get_sigma(h, v), NPGPE_OK);
    assert_int_equal(npgpe_get_gradient(h, v), NPGPE_OK);
    (void)npgpe_get_hessian(h, v); /* ESTATE for methods without one: also a path */
    assert_int_equal(npgpe_get_baselines(h, &b1, &b2), NPGPE_OK);
    assert_int_equal(npgpe_get_hessian_modified(h, &modified), NPGPE_OK);
    assert_int_equal(npgpe_dim(h), dim);
    (void)npgpe_iteration(h);
    (void)npgpe_batch_size(h);
    (void)npgpe_pending(h);
    (void)npgpe_last_error(h);
    (void)npgpe_status_string(NPGPE_ECORRUPT);
    (void)npgpe_version_string();
    assert_int_equal(npgpe_save(h, NULL, 0, &needed), NPGPE_OK);
    assert_true(needed <= SAVE_CAP);
    assert_int_equal(npgpe_save(h, save_buf, SAVE_CAP, &needed), NPGPE_OK);
    assert_int_equal(npgpe_save(h, save_buf, 3, &needed), NPGPE_EINVAL);
}

/* One batch: asks (single and batch forms), tells out of order (single and
 * batch forms), walks every refusal of the loop, then steps. */
static void one_batch(npgpe *h, const config *c, unsigned it)
{
    double thetas[MAX_BATCH * MAX_DIM], rets[MAX_BATCH], extra[MAX_DIM];
    uint64_t ids[MAX_BATCH], extra_id;
    const size_t d = c->dim, n = c->batch;
    const size_t window = c->max_pending ? c->max_pending : n;
    /* Returns of every magnitude now and then: Newton is scale-invariant, the
     * first-order methods get tiny ones so that their mean stays in range. */
    double scale = 1.0;
    if (it % 50 == 7)
        scale = c->method == NPGPE_NEWTON ? 1e300 : 1e-300;

    for (size_t k0 = 0; k0 < n; k0 += window) {
        const size_t m = n - k0 < window ? n - k0 : window;
        if (m >= 2) {
            assert_int_equal(npgpe_sample(h, thetas + k0 * d, ids + k0), NPGPE_OK);
            assert_int_equal(npgpe_sample_batch(h, m - 1, thetas + (k0 + 1) * d, ids + k0 + 1), NPGPE_OK);
        } else {
            assert_int_equal(npgpe_sample(h, thetas + k0 * d, ids + k0), NPGPE_OK);
        }
        if (window < n || k0 + m == n)
            assert_int_not_equal(npgpe_sample(h, extra, &extra_id), NPGPE_OK); /* window full or batch asked */
        if (k0 == 0) {
            assert_int_equal(npgpe_report_return(h, ids[0], 0.0 / 0.0), NPGPE_ENUMERIC);
            assert_int_equal(npgpe_report_return(h, ids[0] + 1234567u, 1.0), NPGPE_EUNKNOWN_ID);
            assert_int_equal(npgpe_step(h), NPGPE_ESTATE);
            assert_int_equal(npgpe_set_antithetic(h, c->antithetic), NPGPE_ESTATE);
            read_everything(h, d); /* saves mid-batch, samples pending */
        }
        for (size_t k = k0; k < k0 + m; ++k)
            rets[k] = objective(thetas + k * d, d, scale);
        /* Tell: the second half of the window by one batch call, then the
         * first half one by one, last first. */
        const size_t half = m / 2;
        assert_int_equal(npgpe_report_batch(h, m - half, ids + k0 + half, rets + k0 + half), NPGPE_OK);
        for (size_t k = k0 + half; k-- > k0;)
            assert_int_equal(npgpe_report_return(h, ids[k], rets[k]), NPGPE_OK);
        assert_int_equal(npgpe_report_return(h, ids[k0], rets[k0]), NPGPE_EUNKNOWN_ID);
    }
    const npgpe_status s = npgpe_step(h);
    if (s != NPGPE_OK) { /* a degenerate batch: dropped, the run goes on */
        assert_int_equal(s, NPGPE_ENUMERIC);
        assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
    }
    read_everything(h, d);
}

/* Under valgrind, whose allocator replaces every malloc and operator new of
 * the process, the counter sees nothing: the tests skip there (and run in the
 * plain and sanitizer builds). */
static int library_calls_are_counted(void)
{
    const double mu = 0.0, sigma = 1.0;
    npgpe *h = NULL;
    alloc_counter_start();
    const npgpe_status s = npgpe_create(&h, NPGPE_NEWTON, 1, &mu, &sigma, 4, 1);
    npgpe_destroy(h);
    const alloc_counts n = alloc_counter_stop();
    return s == NPGPE_OK && n.allocations > 0;
}

static void skip_unless_counting(void)
{
    if (!alloc_counter_works() || !library_calls_are_counted()) {
        print_message("the allocation counter sees nothing here (valgrind?): skipped\n");
        skip();
    }
}

static npgpe *make(const config *c)
{
    const double mean0[MAX_DIM] = {0.2, -0.4, 0.9, 1.7};
    const double sigma[MAX_DIM] = {0.3, 0.2, 0.5, 0.1};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, c->method, c->dim, mean0, sigma, c->batch, 20240611u), NPGPE_OK);
    set_sampling_options(h, c->method, 0.02, 0.3, c->grad_baseline, c->hess_baseline, c->double_sampling,
                         c->max_pending, c->antithetic);
    return h;
}

static void check_config(const config *c)
{
    /* Under valgrind the loop still runs, for memcheck; only the count is moot. */
    const int counting = alloc_counter_works() && library_calls_are_counted();
    npgpe *h = make(c);
    alloc_counter_start();
    for (unsigned it = 0; it < ITERATIONS; ++it)
        one_batch(h, c, it);
    const alloc_counts n = alloc_counter_stop();
    if (counting && (n.allocations || n.frees || n.news || n.deletes))
        fail_msg("method %d dim %zu batch %zu max_pending %zu baselines %d/%d double %d antithetic %d: "
                 "%lu allocations, %lu frees, %lu new, %lu delete in %d iterations",
                 (int)c->method, c->dim, c->batch, c->max_pending, (int)c->grad_baseline,
                 (int)c->hess_baseline, c->double_sampling, c->antithetic, n.allocations, n.frees,
                 n.news, n.deletes, ITERATIONS);
    assert_int_equal(npgpe_iteration(h) > 0, 1);
    npgpe_destroy(h);
}

static void test_counter_sees_allocations(void **state)
{
    (void)state;
    skip_unless_counting();
    /* ... and the library's, through libnpgpe.so's PLT. */
    const double mu = 0.0, sigma = 1.0;
    npgpe *h = NULL;
    alloc_counter_start();
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 1, &mu, &sigma, 4, 1), NPGPE_OK);
    npgpe_destroy(h);
    const alloc_counts n = alloc_counter_stop();
    assert_true(n.allocations > 0);
    assert_int_equal(n.allocations, n.frees);
}

static void test_loop_allocates_nothing_for_every_method_and_option(void **state)
{
    (void)state;
    const size_t dims[] = {1, 4};
    for (int m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m)
        for (size_t di = 0; di < 2; ++di)
            for (int gb = 0; gb < 2; ++gb)
                for (int hb = 0; hb < (m == NPGPE_NEWTON ? 2 : 1); ++hb)
                    for (int ds = 0; ds < (m == NPGPE_NEWTON ? 2 : 1); ++ds)
                        for (int anti = 0; anti < 2; ++anti) {
                            config c = {(npgpe_method)m, dims[di], MAX_BATCH, 0,
                                        (npgpe_baseline)gb, (npgpe_baseline)(m == NPGPE_NEWTON ? hb : 1),
                                        m == NPGPE_NEWTON ? ds : 1, anti};
                            check_config(&c);
                        }
}

static void test_loop_allocates_nothing_with_a_small_pending_window(void **state)
{
    (void)state;
    for (int m = NPGPE_PGPE; m <= NPGPE_NEWTON; ++m)
        for (int anti = 0; anti < 2; ++anti) {
            config c = {(npgpe_method)m, 3, MAX_BATCH, 2, NPGPE_BASELINE_OPTIMAL,
                        NPGPE_BASELINE_OPTIMAL, 1, anti};
            check_config(&c);
        }
}

/* Newton's options beyond the paper: the regression estimator, line search
 * and trust region (whose step-length phases ask for candidate means), sigma
 * adaptation. Phases are driven by npgpe_asks_left, as a host does. */
static void check_newton_options(npgpe_estimator est, npgpe_step_control ctl, int sigma_adaptation,
                                 int antithetic, size_t candidate_evaluations)
{
    const int counting = alloc_counter_works() && library_calls_are_counted();
    config c = {NPGPE_NEWTON, 2, MAX_BATCH, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, antithetic};
    npgpe *h = make(&c);
    assert_int_equal(npgpe_set_estimator(h, est), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(h, ctl), NPGPE_OK);
    assert_int_equal(npgpe_set_candidate_evaluations(h, candidate_evaluations), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, sigma_adaptation), NPGPE_OK);
    double thetas[64 * MAX_DIM], rets[64];
    uint64_t ids[64];
    alloc_counter_start();
    for (unsigned phase = 0; phase < ITERATIONS; ++phase) {
        const size_t n = npgpe_asks_left(h);
        assert_true(n >= 1 && n <= 64);
        assert_int_equal(npgpe_sample_batch(h, n, thetas, ids), NPGPE_OK);
        for (size_t k = 0; k < n; ++k)
            rets[k] = objective(thetas + k * c.dim, c.dim, 1.0);
        assert_int_equal(npgpe_report_batch(h, n, ids, rets), NPGPE_OK);
        const npgpe_status s = npgpe_step(h);
        if (s != NPGPE_OK) {
            assert_int_equal(s, NPGPE_ENUMERIC);
            assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
        }
        read_everything(h, c.dim);
    }
    const alloc_counts a = alloc_counter_stop();
    if (counting && (a.allocations || a.frees || a.news || a.deletes))
        fail_msg("Newton estimator %d step control %d sigma adaptation %d antithetic %d candidates %zu: "
                 "%lu allocations, %lu frees, %lu new, %lu delete in %d phases",
                 (int)est, (int)ctl, sigma_adaptation, antithetic, candidate_evaluations, a.allocations,
                 a.frees, a.news, a.deletes, ITERATIONS);
    npgpe_destroy(h);
}

static void test_newton_options_allocate_nothing(void **state)
{
    (void)state;
    for (int est = 0; est < 2; ++est)
        for (int ctl = 0; ctl < 3; ++ctl)
            for (int sa = 0; sa < 2; ++sa)
                for (int anti = 0; anti < 2; ++anti)
                    for (size_t m = 1; m <= (ctl ? 3u : 1u); m += 2)
                        check_newton_options((npgpe_estimator)est, (npgpe_step_control)ctl, sa, anti, m);
}

/* Sample reuse (the ring, refilled and refitted every step), adaptive
 * sampling (phases of up to 2 x 64 candidate evaluations) and the noise
 * getter: the handle npgpe_create_recommended makes, and reuse under the
 * trust region, on noisy returns so that the adaptive phases grow; the
 * recommended handle on exact returns (amplitude 0), whose batches become
 * one sample and whose line search interpolates; and both with sigma shaped
 * by the Hessian. */
static void check_reuse_loop(npgpe *h, size_t dim, double amplitude, const char *what)
{
    const int counting = alloc_counter_works() && library_calls_are_counted();
    enum { MOST = 128 };
    double thetas[MOST * MAX_DIM], rets[MOST], sd;
    uint64_t ids[MOST];
    unsigned noise = 12345u;
    size_t longest = 0;
    alloc_counter_start();
    for (unsigned phase = 0; phase < ITERATIONS; ++phase) {
        const size_t n = npgpe_asks_left(h);
        assert_true(n >= 1 && n <= MOST);
        longest = n > longest ? n : longest;
        assert_int_equal(npgpe_sample_batch(h, n, thetas, ids), NPGPE_OK);
        for (size_t k = 0; k < n; ++k) {
            noise = noise * 1103515245u + 12345u; /* uniform noise of sd ~0.03 */
            rets[k] = objective(thetas + k * dim, dim, 1.0) + amplitude * ((double)(noise >> 16) / 65536.0 - 0.5);
        }
        assert_int_equal(npgpe_report_batch(h, n, ids, rets), NPGPE_OK);
        const npgpe_status s = npgpe_step(h);
        if (s != NPGPE_OK) {
            assert_int_equal(s, NPGPE_ENUMERIC);
            assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
        }
        (void)npgpe_get_noise_estimate(h, &sd);
        read_everything(h, dim);
    }
    const alloc_counts a = alloc_counter_stop();
    if (counting && (a.allocations || a.frees || a.news || a.deletes))
        fail_msg("%s: %lu allocations, %lu frees, %lu new, %lu delete in %d phases", what, a.allocations,
                 a.frees, a.news, a.deletes, ITERATIONS);
    assert_true(npgpe_iteration(h) > 0);
    assert_true(longest > 2); /* adaptive phases, or batches */
}

/* The average of the means over the last fifth of the budget, and the
 * windows kept besides for a run without one: kept at the end of each
 * iteration and read after every phase. Phases before the budget's window
 * run uncounted. */
static void test_the_average_of_the_means_allocates_nothing(void **state)
{
    (void)state;
    const int counting = alloc_counter_works() && library_calls_are_counted();
    enum { MOST = 128, DIM = 3 };
    const double mean0[DIM] = {0.2, -0.4, 0.9}, sigma[DIM] = {0.3, 0.2, 0.5};
    const uint64_t budget = 3000;
    double thetas[MOST * DIM], rets[MOST], average[DIM];
    uint64_t ids[MOST];
    unsigned noise = 12345u;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, DIM, mean0, sigma, 5), NPGPE_OK);
    assert_int_equal(npgpe_set_max_evaluations(h, budget), NPGPE_OK);
    size_t iterations = 0;
    for (int counted = 0; counted <= 1; ++counted) {
        if (counted)
            alloc_counter_start();
        while (npgpe_asks_left(h) > 0 && (counted || npgpe_evaluations(h) < budget - budget / 5)) {
            const size_t n = npgpe_asks_left(h), it = npgpe_iteration(h);
            assert_true(n <= MOST);
            assert_int_equal(npgpe_sample_batch(h, n, thetas, ids), NPGPE_OK);
            for (size_t k = 0; k < n; ++k) {
                noise = noise * 1103515245u + 12345u;
                rets[k] = objective(thetas + k * DIM, DIM, 1.0) + 0.1 * ((double)(noise >> 16) / 65536.0 - 0.5);
            }
            assert_int_equal(npgpe_report_batch(h, n, ids, rets), NPGPE_OK);
            if (npgpe_asks_left(h) == 0 && npgpe_step(h) != NPGPE_OK)
                assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
            assert_int_equal(npgpe_get_average_mean(h, average), NPGPE_OK);
            iterations += counted && npgpe_iteration(h) != it;
        }
    }
    const alloc_counts a = alloc_counter_stop();
    if (counting && (a.allocations || a.frees || a.news || a.deletes))
        fail_msg("average mean: %lu allocations, %lu frees, %lu new, %lu delete", a.allocations, a.frees,
                 a.news, a.deletes);
    assert_true(iterations >= 2); /* iterations of the window were counted */
    npgpe_destroy(h);
}

static void test_sample_reuse_and_adaptive_sampling_allocate_nothing(void **state)
{
    (void)state;
    const double mean0[MAX_DIM] = {0.2, -0.4, 0.9, 1.7};
    const double sigma[MAX_DIM] = {0.3, 0.2, 0.5, 0.1};
    for (size_t dim = 1; dim <= 3; dim += 2) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create_recommended(&h, dim, mean0, sigma, 99), NPGPE_OK);
        check_reuse_loop(h, dim, 0.1, "npgpe_create_recommended");
        npgpe_destroy(h);
        assert_int_equal(npgpe_create_recommended(&h, dim, mean0, sigma, 99), NPGPE_OK);
        check_reuse_loop(h, dim, 0.0, "npgpe_create_recommended, exact returns");
        double sd = -1.0;
        assert_int_equal(npgpe_get_noise_estimate(h, &sd), NPGPE_OK);
        assert_true(sd == 0.0); /* the exact path was the one measured */
        npgpe_destroy(h);
        for (int exact = 0; exact <= 1; ++exact) { /* sigma shaped by the Hessian */
            assert_int_equal(npgpe_create_recommended(&h, dim, mean0, sigma, 97), NPGPE_OK);
            assert_int_equal(npgpe_set_sigma_shape(h, 1), NPGPE_OK);
            check_reuse_loop(h, dim, exact ? 0.0 : 0.1, exact ? "recommended, sigma shaped, exact returns"
                                                          : "recommended, sigma shaped");
            npgpe_destroy(h);
        }
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, dim, mean0, sigma, 4, 98), NPGPE_OK);
        assert_int_equal(npgpe_set_sample_reuse(h, 40), NPGPE_OK);
        assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_TRUST_REGION), NPGPE_OK);
        assert_int_equal(npgpe_set_adaptive_sampling(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_max_pending(h, 128), NPGPE_OK);
        check_reuse_loop(h, dim, 0.1, "sample reuse, trust region");
        npgpe_destroy(h);
    }
}

/* ---- allocation failure -------------------------------------------------- */

static int skip_without_injection(void)
{
    skip_unless_counting();
    if (!alloc_counter_fail_nth(0)) {
        print_message("allocation failures cannot be injected under a sanitizer\n");
        return 1;
    }
    return 0;
}

/* Calls f(ctx) with its nth allocation failing. Returns 1 if that allocation
 * was made: f then failed with NPGPE_ENOMEM and left nothing allocated; 0 if
 * f made fewer than n allocations, and then succeeded. */
typedef npgpe_status (*fallible)(void *ctx);
static int fails_at_allocation(unsigned long n, fallible f, void *ctx)
{
    alloc_counter_start();
    alloc_counter_fail_nth(n);
    const npgpe_status s = f(ctx);
    const int failed = alloc_counter_failed();
    alloc_counter_fail_nth(0);
    alloc_counter_stop();
    assert_int_equal(s, failed ? NPGPE_ENOMEM : NPGPE_OK);
    if (failed)
        assert_int_equal(alloc_counter_live(), 0);
    return failed;
}

/* A handle of dim 2, batch 6, seed 5, made while allocation succeeds. */
static npgpe *create_small(npgpe_method m)
{
    const double mean0[2] = {0, 1}, sigma[2] = {1, 2};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, m, 2, mean0, sigma, 6, 5), NPGPE_OK);
    return h;
}

static npgpe_status create_newton3(void *out)
{
    const double mean0[3] = {0, 1, 2}, sigma[3] = {1, 1, 1};
    return npgpe_create(out, NPGPE_NEWTON, 3, mean0, sigma, 10, 5);
}

/* At large d the noise-aware step's matrix products are where Eigen would
 * reach for heap workspace (its blocked products allocate above 128 KiB of
 * blocking buffers): a Newton step at d = 300 must allocate nothing. */
static void test_newton_step_at_large_dim_allocates_nothing(void **state)
{
    (void)state;
    enum { D = 300, BATCH = 400 };
    static double mean0[D], sigma[D], theta[D];
    for (size_t i = 0; i < D; ++i) {
        mean0[i] = 0.01 * (double)(i % 7);
        sigma[i] = 0.1;
    }
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, D, mean0, sigma, BATCH, 3), NPGPE_OK);
    const int counting = alloc_counter_works() && library_calls_are_counted();
    for (int it = 0; it < 2; ++it) {
        uint64_t id;
        while (npgpe_asks_left(h) > 0) {
            assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
            double r = 0.0;
            for (size_t i = 0; i < D; ++i)
                r -= (1.0 + (double)(i % 3)) * theta[i] * theta[i];
            assert_int_equal(npgpe_report_return(h, id, r), NPGPE_OK);
        }
        alloc_counter_start();
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        const alloc_counts n = alloc_counter_stop();
        if (counting && (n.allocations || n.news))
            fail_msg("Newton step %d at d = %d: %lu allocations, %lu new", it, D, n.allocations, n.news);
    }
    npgpe_destroy(h);
}

static void test_failed_allocation_in_create_is_enomem_and_leaks_nothing(void **state)
{
    (void)state;
    if (skip_without_injection())
        skip();
    unsigned long n = 1;
    npgpe *h = (npgpe *)&n; /* must be set to NULL on failure */
    for (; fails_at_allocation(n, create_newton3, &h); ++n) {
        assert_null(h);
        h = (npgpe *)&n;
    }
    npgpe_destroy(h);
    assert_true(n > 3); /* the handle, the generator and Eigen's arrays were all tried */
}

static npgpe_status set_max_pending_4(void *h) { return npgpe_set_max_pending(h, 4); }

static void test_failed_allocation_in_set_max_pending_changes_nothing(void **state)
{
    (void)state;
    if (skip_without_injection())
        skip();
    npgpe *h = create_small(NPGPE_PGPE);
    static unsigned char before[SAVE_CAP], after[SAVE_CAP];
    size_t nb = 0, na = 0;
    assert_int_equal(npgpe_save(h, before, sizeof before, &nb), NPGPE_OK);
    unsigned long n = 1;
    for (; fails_at_allocation(n, set_max_pending_4, h); ++n) {
        assert_true(npgpe_last_error(h)[0] != '\0');
        assert_int_equal(npgpe_save(h, after, sizeof after, &na), NPGPE_OK);
        assert_int_equal(na, nb);
        assert_memory_equal(before, after, nb);
    }
    assert_true(n > 1);
    npgpe_destroy(h);
}

static size_t saved_len;
static npgpe_status load_saved(void *out) { return npgpe_load(out, save_buf, saved_len); }

static void test_failed_allocation_in_load_is_enomem_and_leaks_nothing(void **state)
{
    (void)state;
    if (skip_without_injection())
        skip();
    npgpe *h = create_small(NPGPE_NEWTON);
    double theta[2];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_int_equal(npgpe_save(h, save_buf, sizeof save_buf, &saved_len), NPGPE_OK);
    npgpe_destroy(h);
    unsigned long n = 1;
    npgpe *g = (npgpe *)&n;
    for (; fails_at_allocation(n, load_saved, &g); ++n) {
        assert_null(g);
        g = (npgpe *)&n;
    }
    npgpe_destroy(g);
    assert_true(n > 3);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_counter_sees_allocations),
    cmocka_unit_test(test_loop_allocates_nothing_for_every_method_and_option),
    cmocka_unit_test(test_loop_allocates_nothing_with_a_small_pending_window),
    cmocka_unit_test(test_newton_options_allocate_nothing),
    cmocka_unit_test(test_sample_reuse_and_adaptive_sampling_allocate_nothing),
    cmocka_unit_test(test_the_average_of_the_means_allocates_nothing),
    cmocka_unit_test(test_newton_step_at_large_dim_allocates_nothing),
    cmocka_unit_test(test_failed_allocation_in_create_is_enomem_and_leaks_nothing),
    cmocka_unit_test(test_failed_allocation_in_set_max_pending_changes_nothing),
    cmocka_unit_test(test_failed_allocation_in_load_is_enomem_and_leaks_nothing),
)
