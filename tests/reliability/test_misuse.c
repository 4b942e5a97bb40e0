/* Every misuse of the API (the tables in docs/reliability.md): its
 * status, a message, and the guarantee that the handle is unchanged (its
 * checkpoint blob is byte-identical before and after) and that no pending
 * sample is lost (each can still be told afterwards). Run with
 * NPGPE_PRINT_MISUSE=1 to print every message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include <cmocka.h>

#include <npgpe.h>

#define D 3
#define BATCH 8

static int print_messages = 0;

typedef struct {
    unsigned char *blob;
    size_t len;
} snapshot;

static snapshot take(const npgpe *h)
{
    snapshot s = {NULL, 0};
    assert_int_equal(npgpe_save(h, NULL, 0, &s.len), NPGPE_OK);
    s.blob = malloc(s.len);
    assert_non_null(s.blob);
    assert_int_equal(npgpe_save(h, s.blob, s.len, &s.len), NPGPE_OK);
    return s;
}

static void expect_same(const npgpe *h, snapshot *before, const char *what)
{
    snapshot after = take(h);
    if (after.len != before->len || memcmp(after.blob, before->blob, after.len) != 0)
        fail_msg("%s changed the handle", what);
    free(after.blob);
    free(before->blob);
}

/* Runs `call` on h and checks status, message and that nothing changed. */
#define REFUSED(h, call, status)                                                                   \
    do {                                                                                           \
        snapshot before_ = take(h);                                                                \
        const npgpe_status got_ = (call);                                                          \
        if (got_ != (status))                                                                      \
            fail_msg("%s: expected %s, got %s (%s)", #call, npgpe_status_string(status),           \
                     npgpe_status_string(got_), npgpe_last_error(h));                              \
        if (npgpe_last_error(h)[0] == '\0')                                                        \
            fail_msg("%s: no message", #call);                                                     \
        if (print_messages)                                                                        \
            print_message("%-70s %-18s %s\n", #call, npgpe_status_string(got_), npgpe_last_error(h)); \
        expect_same(h, &before_, #call);                                                           \
    } while (0)

static const double mean0[D] = {0.5, -1.0, 2.0}, sigma0[D] = {0.1, 0.2, 0.3};

static npgpe *fresh(npgpe_method m)
{
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, m, D, mean0, sigma0, BATCH, 99), NPGPE_OK);
    return h;
}

typedef struct {
    uint64_t id[BATCH];
    double theta[BATCH][D];
    size_t n;
} asked;

static void ask(npgpe *h, asked *a, size_t k)
{
    for (size_t i = 0; i < k; ++i, ++a->n)
        assert_int_equal(npgpe_sample(h, a->theta[a->n], &a->id[a->n]), NPGPE_OK);
}

static double value(const double *theta) { return -(theta[0] * theta[0]) - 2.0 * theta[1] * theta[1] + theta[2]; }

/* Tells every sample of `a` from index `from` on, then steps: the samples
 * pending through the misuses were not lost. */
static void finish(npgpe *h, const asked *a, size_t from)
{
    for (size_t i = from; i < a->n; ++i)
        assert_int_equal(npgpe_report_return(h, a->id[i], value(a->theta[i])), NPGPE_OK);
    assert_int_equal(npgpe_pending(h), 0);
    assert_int_equal(npgpe_step(h), NPGPE_OK);
}

/* A new handle of method m whose first k samples are asked into *a. */
static npgpe *fresh_asking(npgpe_method m, asked *a, size_t k)
{
    npgpe *h = fresh(m);
    a->n = 0;
    ask(h, a, k);
    return h;
}

/* ---- create ------------------------------------------------------------- */

static void expect_create_refused(npgpe_method m, size_t dim, const double *mu, const double *sigma,
                                  size_t batch, const char *what)
{
    npgpe *h = (npgpe *)&dim;
    const npgpe_status s = npgpe_create(&h, m, dim, mu, sigma, batch, 1);
    if (s != NPGPE_EINVAL || h != NULL)
        fail_msg("create with %s: %s, handle %p", what, npgpe_status_string(s), (void *)h);
    /* npgpe_validate_create gives the same status and a reason naming the argument. */
    char msg[256] = "";
    const npgpe_status v = npgpe_validate_create(m, dim, mu, sigma, batch, 1, msg, sizeof msg);
    if (v != s)
        fail_msg("create with %s: validate gave %d, create %d", what, (int)v, (int)s);
    const char *names[] = {"mean0", "sigma", "batch_size", "method", "dim"};
    for (size_t k = 0; k < sizeof names / sizeof *names; ++k)
        if (strstr(what, names[k])) {
            if (!strstr(msg, names[k]))
                fail_msg("create with %s: the reason \"%s\" does not name %s", what, msg, names[k]);
            break;
        }
    if (print_messages)
        print_message("create with %-58s %-18s %s\n", what, npgpe_status_string(s), msg);
}

static void test_create_refuses_bad_arguments(void **state)
{
    (void)state;
    double big_mu[4100], big_sigma[4100];
    for (size_t i = 0; i < 4100; ++i)
        big_mu[i] = 0.0, big_sigma[i] = 1.0;
    assert_int_equal(npgpe_create(NULL, NPGPE_PGPE, D, mean0, sigma0, BATCH, 1), NPGPE_EINVAL);
    expect_create_refused(NPGPE_PGPE, D, NULL, sigma0, BATCH, "mean0 NULL");
    expect_create_refused(NPGPE_PGPE, D, mean0, NULL, BATCH, "sigma NULL");
    expect_create_refused(NPGPE_NEWTON, 0, mean0, sigma0, BATCH, "dim 0");
    expect_create_refused(NPGPE_NEWTON, 4097, big_mu, big_sigma, BATCH, "Newton dim 4097 (dim^2 too large)");
    expect_create_refused(NPGPE_NEWTON, SIZE_MAX, big_mu, big_sigma, BATCH, "Newton dim SIZE_MAX");
    expect_create_refused(NPGPE_PGPE, SIZE_MAX, big_mu, big_sigma, BATCH, "PGPE dim SIZE_MAX");
    expect_create_refused(NPGPE_PGPE, SIZE_MAX / 4, big_mu, big_sigma, BATCH, "PGPE dim SIZE_MAX/4");
    expect_create_refused((npgpe_method)3, D, mean0, sigma0, BATCH, "method 3");
    expect_create_refused((npgpe_method)-1, D, mean0, sigma0, BATCH, "method -1");
    expect_create_refused(NPGPE_NEWTON, D, mean0, sigma0, 0, "batch_size 0");
    expect_create_refused(NPGPE_NEWTON, D, mean0, sigma0, 1, "batch_size 1");
    const double bad_sigma[] = {0.0, -1.0, NAN, INFINITY, -INFINITY, 1e-51, 1e51};
    const double bad_mu[] = {NAN, INFINITY, -INFINITY, 1e301, -1e301};
    char what[64];
    for (size_t k = 0; k < sizeof bad_sigma / sizeof *bad_sigma; ++k) {
        double s[D] = {1, 1, 1};
        s[k % D] = bad_sigma[k];
        snprintf(what, sizeof what, "sigma[%zu] = %g", k % D, bad_sigma[k]);
        expect_create_refused(NPGPE_NEWTON, D, mean0, s, BATCH, what);
    }
    for (size_t k = 0; k < sizeof bad_mu / sizeof *bad_mu; ++k) {
        double m[D] = {0, 0, 0};
        m[k % D] = bad_mu[k];
        snprintf(what, sizeof what, "mean0[%zu] = %g", k % D, bad_mu[k]);
        expect_create_refused(NPGPE_PGPE, D, m, sigma0, BATCH, what);
    }
    /* The boundaries themselves are accepted. */
    const double s_edge[D] = {1e-50, 1e50, 1}, m_edge[D] = {1e300, -1e300, 0};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, D, m_edge, s_edge, 2, 1), NPGPE_OK);
    npgpe_destroy(h);
}

/* ---- NULL handles and buffers ------------------------------------------- */

static void test_null_handle_is_einval_everywhere(void **state)
{
    (void)state;
    double v[D * D];
    uint64_t id = 0;
    int flag;
    unsigned flags;
    size_t n;
    assert_int_equal(npgpe_set_step_size(NULL, 1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_gradient_baseline(NULL, NPGPE_BASELINE_NONE), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_hessian_baseline(NULL, NPGPE_BASELINE_NONE), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_double_sampling(NULL, 0), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_antithetic(NULL, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_max_pending(NULL, 4), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_eigen_floor(NULL, 0.1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_estimator(NULL, NPGPE_ESTIMATOR_SCORE), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_step_control(NULL, NPGPE_STEP_UNIT), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_candidate_evaluations(NULL, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_sigma_adaptation(NULL, 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_sample(NULL, v, &id), NPGPE_EINVAL);
    assert_int_equal(npgpe_sample_batch(NULL, 1, v, &id), NPGPE_EINVAL);
    assert_int_equal(npgpe_report_return(NULL, 1, 1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_report_batch(NULL, 1, &id, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_step(NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_discard_batch(NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_mean(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_sigma(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_gradient(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_hessian(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_baselines(NULL, v, v + 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_hessian_modified(NULL, &flag), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_step_flags(NULL, &flags), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_step_length(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_save(NULL, NULL, 0, &n), NPGPE_EINVAL);
    uint64_t u64;
    npgpe_stop_reason why;
    assert_int_equal(npgpe_set_max_evaluations(NULL, 5), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_target_return(NULL, 1.0), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_xtol(NULL, 1e-3), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_no_progress_iterations(NULL, 3), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_max_evaluations(NULL, &u64), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_target_return(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_xtol(NULL, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_no_progress_iterations(NULL, &n), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_best(NULL, v, v + 1), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_bounds(NULL, v, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_bounds(NULL, v, v), NPGPE_EINVAL);
    assert_int_equal(npgpe_optimize(NULL, NULL, NULL, &why), NPGPE_EINVAL);
    assert_int_equal(npgpe_should_stop(NULL), NPGPE_STOP_NONE);
    assert_int_equal(npgpe_evaluations(NULL), 0);
    assert_int_equal(npgpe_iteration(NULL), 0);
    assert_int_equal(npgpe_dim(NULL), 0);
    assert_int_equal(npgpe_batch_size(NULL), 0);
    assert_int_equal(npgpe_pending(NULL), 0);
    assert_int_equal(npgpe_asks_left(NULL), 0);
    assert_non_null(npgpe_last_error(NULL));
    assert_true(npgpe_last_error(NULL)[0] != '\0');
    npgpe_destroy(NULL);
    assert_string_equal(npgpe_status_string((npgpe_status)12345), "unknown status");
    assert_string_equal(npgpe_stop_reason_string((npgpe_stop_reason)12345), "unknown stop reason");
    assert_non_null(npgpe_version_string());
}

static void test_null_buffers_are_einval_and_change_nothing(void **state)
{
    (void)state;
    asked a;
    npgpe *h = fresh_asking(NPGPE_NEWTON, &a, 3);
    double theta[D];
    uint64_t id;
    REFUSED(h, npgpe_sample(h, NULL, &id), NPGPE_EINVAL);
    REFUSED(h, npgpe_sample(h, theta, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_sample_batch(h, 2, NULL, &id), NPGPE_EINVAL);
    REFUSED(h, npgpe_sample_batch(h, 2, theta, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_report_batch(h, 1, NULL, theta), NPGPE_EINVAL);
    REFUSED(h, npgpe_report_batch(h, 1, a.id, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_mean(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_sigma(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_gradient(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_hessian(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_hessian_modified(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_step_flags(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_get_step_length(h, NULL), NPGPE_EINVAL);
    REFUSED(h, npgpe_save(h, NULL, 0, NULL), NPGPE_EINVAL);
    unsigned char tiny[4] = {1, 2, 3, 4};
    size_t needed = 0;
    REFUSED(h, npgpe_save(h, tiny, sizeof tiny, &needed), NPGPE_EINVAL);
    assert_true(needed > sizeof tiny);
    assert_int_equal(tiny[0] + tiny[3], 5); /* untouched */
    /* Both baselines may be NULL: a no-op read, not an error. */
    assert_int_equal(npgpe_get_baselines(h, NULL, NULL), NPGPE_OK);
    /* Zero-length batch forms succeed and do nothing. */
    assert_int_equal(npgpe_sample_batch(h, 0, NULL, NULL), NPGPE_OK);
    assert_int_equal(npgpe_report_batch(h, 0, NULL, NULL), NPGPE_OK);
    ask(h, &a, BATCH - 3);
    finish(h, &a, 0);
    npgpe_destroy(h);
}

/* ---- options ------------------------------------------------------------ */

static void test_setters_refuse_values_outside_their_domain(void **state)
{
    (void)state;
    npgpe *h = fresh(NPGPE_PGPE);
    REFUSED(h, npgpe_set_step_size(h, 0.0), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_step_size(h, -1.0), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_step_size(h, NAN), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_step_size(h, INFINITY), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_gradient_baseline(h, (npgpe_baseline)2), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_gradient_baseline(h, (npgpe_baseline)-1), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_max_pending(h, 0), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_max_pending(h, ((size_t)1 << 24) + 1), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_max_pending(h, SIZE_MAX), NPGPE_EINVAL);
    /* Newton-only settings on PGPE. */
    REFUSED(h, npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_double_sampling(h, 0), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_eigen_floor(h, 0.1), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_candidate_evaluations(h, 2), NPGPE_ESTATE);
    REFUSED(h, npgpe_get_hessian(h, (double[D * D]){0}), NPGPE_ESTATE);
    npgpe_destroy(h);

    h = fresh(NPGPE_NEWTON);
    REFUSED(h, npgpe_set_step_size(h, 0.5), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_hessian_baseline(h, (npgpe_baseline)7), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_eigen_floor(h, 0.0), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_eigen_floor(h, 1.5), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_eigen_floor(h, NAN), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_estimator(h, (npgpe_estimator)2), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_step_control(h, (npgpe_step_control)3), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_candidate_evaluations(h, 0), NPGPE_EINVAL);
    REFUSED(h, npgpe_set_candidate_evaluations(h, ((size_t)1 << 20) + 1), NPGPE_EINVAL);
    npgpe_destroy(h);
}

/* The first sample of a batch refuses options that do not fit together:
 * NPGPE_EINVAL with a message naming both, nothing drawn, nothing changed
 * (the same asks left, nothing pending, the same options), and the save
 * refused too, since no load would take its blob. */
static void expect_refused_at_batch_start(npgpe *h, const char *one, const char *other)
{
    double options[15], theta[2 * D];
    uint64_t ids[2] = {0, 0};
    size_t needed = 0;
    unsigned char blob[1];
    for (int o = 0; o < 15; ++o)
        assert_int_equal(npgpe_get_option(h, (npgpe_option)o, &options[o]), NPGPE_OK);
    const size_t left = npgpe_asks_left(h);
    assert_int_equal(npgpe_sample(h, theta, ids), NPGPE_EINVAL);
    if (!strstr(npgpe_last_error(h), one) || !strstr(npgpe_last_error(h), other))
        fail_msg("\"%s\" does not name %s and %s", npgpe_last_error(h), one, other);
    if (print_messages)
        print_message("%-70s %-18s %s\n", "first npgpe_sample", "NPGPE_EINVAL", npgpe_last_error(h));
    assert_int_equal(npgpe_sample_batch(h, 2, theta, ids), NPGPE_EINVAL);
    assert_int_equal(npgpe_sample_batch(h, 0, NULL, NULL), NPGPE_OK); /* draws nothing */
    assert_int_equal(npgpe_save(h, NULL, 0, &needed), NPGPE_OK);    /* the size query answers */
    assert_int_equal(npgpe_save(h, blob, needed, &needed), NPGPE_EINVAL);
    assert_true(ids[0] == 0 && ids[1] == 0);
    assert_int_equal(npgpe_asks_left(h), left);
    assert_int_equal(npgpe_pending(h), 0);
    for (int o = 0; o < 15; ++o) {
        double v;
        assert_int_equal(npgpe_get_option(h, (npgpe_option)o, &v), NPGPE_OK);
        assert_true(v == options[o]);
    }
}

/* The regression estimator on a batch of 8 < 10 coefficients needs sample
 * reuse, whichever is set first; with it the whole batch is asked and told. */
static void test_regression_on_a_small_batch_without_reuse_is_refused(void **state)
{
    (void)state;
    npgpe *h = fresh(NPGPE_NEWTON);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    expect_refused_at_batch_start(h, "regression estimator", "sample_reuse");
    assert_int_equal(npgpe_set_sample_reuse(h, 30), NPGPE_OK);
    asked a = {.n = 0};
    ask(h, &a, BATCH);
    finish(h, &a, 0);
    npgpe_destroy(h);
}

static void test_antithetic_layouts_that_cannot_pair_are_refused(void **state)
{
    (void)state;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_PGPE, D, mean0, sigma0, 7, 1), NPGPE_OK);
    REFUSED(h, npgpe_set_antithetic(h, 1), NPGPE_EINVAL); /* odd batch: never valid */
    npgpe_destroy(h);

    /* Odd max_pending, in either order of the setters; an even one then serves. */
    for (int antithetic_first = 0; antithetic_first <= 1; ++antithetic_first) {
        h = fresh(NPGPE_PGPE);
        if (antithetic_first)
            assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_max_pending(h, 3), NPGPE_OK);
        assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
        expect_refused_at_batch_start(h, "antithetic", "max_pending");
        assert_int_equal(npgpe_set_max_pending(h, BATCH), NPGPE_OK);
        asked a = {.n = 0};
        ask(h, &a, BATCH);
        finish(h, &a, 0);
        npgpe_destroy(h);
    }

    /* Newton with double sampling needs a pair in each half: batch 2 cannot. */
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, D, mean0, sigma0, 2, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
    expect_refused_at_batch_start(h, "double sampling", "antithetic");
    assert_int_equal(npgpe_set_double_sampling(h, 0), NPGPE_OK);
    asked a = {.n = 0};
    ask(h, &a, 2);
    finish(h, &a, 0);
    /* A later batch checks again. */
    assert_int_equal(npgpe_set_double_sampling(h, 1), NPGPE_OK);
    expect_refused_at_batch_start(h, "double sampling", "antithetic");
    npgpe_destroy(h);
}

static void test_setters_after_sampling_started_are_estate(void **state)
{
    (void)state;
    asked a;
    npgpe *h = fresh_asking(NPGPE_NEWTON, &a, 1);
    REFUSED(h, npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_double_sampling(h, 0), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_antithetic(h, 1), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_max_pending(h, 4), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_eigen_floor(h, 0.1), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_estimator(h, NPGPE_ESTIMATOR_SCORE), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_step_control(h, NPGPE_STEP_TRUST_REGION), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_candidate_evaluations(h, 2), NPGPE_ESTATE);
    REFUSED(h, npgpe_set_sigma_adaptation(h, 1), NPGPE_ESTATE);
    ask(h, &a, BATCH - 1);
    finish(h, &a, 0);
    npgpe_destroy(h);

    h = fresh(NPGPE_PGPE);
    ask(h, &(asked){.n = 0}, 1);
    REFUSED(h, npgpe_set_step_size(h, 0.5), NPGPE_ESTATE);
    npgpe_destroy(h);
}

/* ---- ask / tell --------------------------------------------------------- */

static void test_asking_past_the_batch_or_the_pending_bound_is_estate(void **state)
{
    (void)state;
    npgpe *h = fresh(NPGPE_NATURAL);
    asked a = {.n = 0};
    double theta[BATCH * D];
    uint64_t ids[BATCH];
    ask(h, &a, BATCH - 2);
    REFUSED(h, npgpe_sample_batch(h, 3, theta, ids), NPGPE_ESTATE); /* all or nothing */
    ask(h, &a, 2);
    REFUSED(h, npgpe_sample(h, theta, ids), NPGPE_ESTATE);
    REFUSED(h, npgpe_sample_batch(h, 1, theta, ids), NPGPE_ESTATE);
    REFUSED(h, npgpe_sample_batch(h, SIZE_MAX, theta, ids), NPGPE_ESTATE);
    finish(h, &a, 0);
    npgpe_destroy(h);

    h = fresh(NPGPE_PGPE);
    assert_int_equal(npgpe_set_max_pending(h, 3), NPGPE_OK);
    a.n = 0;
    ask(h, &a, 3);
    REFUSED(h, npgpe_sample(h, theta, ids), NPGPE_ESTATE);
    assert_int_equal(npgpe_report_return(h, a.id[1], 1.0), NPGPE_OK);
    ask(h, &a, 1); /* a slot came free */
    npgpe_destroy(h);
}

static void test_telling_an_id_that_is_not_pending_is_eunknown_id(void **state)
{
    (void)state;
    asked a;
    npgpe *h = fresh_asking(NPGPE_NEWTON, &a, 4);
    assert_int_equal(npgpe_report_return(h, a.id[0], value(a.theta[0])), NPGPE_OK);
    REFUSED(h, npgpe_report_return(h, a.id[0], 1.0), NPGPE_EUNKNOWN_ID);         /* already told */
    REFUSED(h, npgpe_report_return(h, 0, 1.0), NPGPE_EUNKNOWN_ID);               /* never issued */
    REFUSED(h, npgpe_report_return(h, a.id[3] + (1u << 24), 1.0), NPGPE_EUNKNOWN_ID); /* the next one */
    REFUSED(h, npgpe_report_return(h, a.id[1] ^ 0x5a5a0000ull, 1.0), NPGPE_EUNKNOWN_ID);
    REFUSED(h, npgpe_report_return(h, UINT64_MAX, 1.0), NPGPE_EUNKNOWN_ID);
    REFUSED(h, npgpe_report_return(h, a.id[1] | 0xfff, 1.0), NPGPE_EUNKNOWN_ID); /* beyond the table */
    REFUSED(h, npgpe_report_return(h, 0, NAN), NPGPE_EUNKNOWN_ID);               /* the id is checked first */
    /* Batch tell: all or nothing. */
    const uint64_t twice[2] = {a.id[1], a.id[1]}, with_told[2] = {a.id[2], a.id[0]};
    const double two[2] = {1.0, 2.0};
    REFUSED(h, npgpe_report_batch(h, 2, twice, two), NPGPE_EUNKNOWN_ID);
    REFUSED(h, npgpe_report_batch(h, 2, with_told, two), NPGPE_EUNKNOWN_ID);
    ask(h, &a, BATCH - 4);
    finish(h, &a, 1);
    /* An id from the batch before this one. */
    REFUSED(h, npgpe_report_return(h, a.id[2], 1.0), NPGPE_EUNKNOWN_ID);
    /* An id from a discarded batch. */
    asked b = {.n = 0};
    ask(h, &b, 2);
    assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
    assert_int_equal(npgpe_pending(h), 0);
    REFUSED(h, npgpe_report_return(h, b.id[0], 1.0), NPGPE_EUNKNOWN_ID);
    npgpe_destroy(h);
}

static void test_non_finite_returns_are_enumeric_and_the_sample_stays_pending(void **state)
{
    (void)state;
    for (int anti = 0; anti < 2; ++anti) {
        npgpe *h = fresh(NPGPE_NEWTON);
        assert_int_equal(npgpe_set_antithetic(h, anti), NPGPE_OK);
        asked a = {.n = 0};
        ask(h, &a, 4);
        if (anti) /* half a pair told: the other half waits */
            assert_int_equal(npgpe_report_return(h, a.id[1], value(a.theta[1])), NPGPE_OK);
        const double bad[] = {NAN, -NAN, INFINITY, -INFINITY};
        for (size_t k = 0; k < 4; ++k) {
            REFUSED(h, npgpe_report_return(h, a.id[0], bad[k]), NPGPE_ENUMERIC);
            const uint64_t ids[2] = {a.id[2], a.id[0]};
            const double rets[2] = {1.0, bad[k]};
            REFUSED(h, npgpe_report_batch(h, 2, ids, rets), NPGPE_ENUMERIC);
        }
        assert_int_equal(npgpe_pending(h), 4);
        /* Still pending: a finite value is taken, 1e308 included. */
        assert_int_equal(npgpe_report_return(h, a.id[0], 1e308), NPGPE_OK);
        a.theta[0][0] = 0; /* (value no longer used for it) */
        ask(h, &a, BATCH - 4);
        for (size_t i = anti ? 2 : 1; i < a.n; ++i)
            assert_int_equal(npgpe_report_return(h, a.id[i], value(a.theta[i])), NPGPE_OK);
        const npgpe_status s = npgpe_step(h);
        assert_true(s == NPGPE_OK || s == NPGPE_ENUMERIC);
        npgpe_destroy(h);
    }
}

/* ---- step --------------------------------------------------------------- */

static void test_step_before_the_batch_is_complete_is_estate(void **state)
{
    (void)state;
    npgpe *h = fresh(NPGPE_PGPE);
    REFUSED(h, npgpe_step(h), NPGPE_ESTATE); /* nothing asked */
    asked a = {.n = 0};
    ask(h, &a, BATCH);
    REFUSED(h, npgpe_step(h), NPGPE_ESTATE); /* asked, none told */
    for (size_t i = 0; i + 1 < BATCH; ++i)
        assert_int_equal(npgpe_report_return(h, a.id[i], value(a.theta[i])), NPGPE_OK);
    REFUSED(h, npgpe_step(h), NPGPE_ESTATE); /* one missing */
    finish(h, &a, BATCH - 1);
    npgpe_destroy(h);
}

static void run_identical(npgpe *h, double r)
{
    double theta[D];
    uint64_t id;
    for (size_t i = 0; i < BATCH; ++i) {
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        assert_int_equal(npgpe_report_return(h, id, r), NPGPE_OK);
    }
}

static void test_identical_returns_give_a_zero_step_or_enumeric_never_a_random_one(void **state)
{
    (void)state;
    const double levels[] = {0.0, 3.7, -1e300, 1e-300, 1e308};
    for (size_t k = 0; k < 5; ++k) {
        /* Both baselines optimal: gradient and Hessian are exactly zero, a
         * batch without information: the mean stays and the step says so. */
        npgpe *h = fresh(NPGPE_NEWTON);
        run_identical(h, levels[k]);
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        double mu[D];
        unsigned flags = 0;
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        assert_memory_equal(mu, mean0, sizeof mu);
        assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
        assert_true(flags & NPGPE_FLAG_NO_INFORMATION);
        npgpe_destroy(h);

        /* No gradient baseline: a gradient (of pure sampling noise) with a
         * zero Hessian. The noise-aware step stays (no curvature, nothing
         * scales a step); the paper's rule refuses it and keeps the batch. */
        if (levels[k] == 0.0)
            continue;
        h = fresh(NPGPE_NEWTON);
        assert_int_equal(npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
        run_identical(h, levels[k]);
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        assert_memory_equal(mu, mean0, sizeof mu);
        assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
        assert_true(flags & NPGPE_FLAG_NO_INFORMATION);
        npgpe_destroy(h);

        h = fresh(NPGPE_NEWTON);
        assert_int_equal(npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
        assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
        run_identical(h, levels[k]);
        REFUSED(h, npgpe_step(h), NPGPE_ENUMERIC);
        REFUSED(h, npgpe_step(h), NPGPE_ENUMERIC); /* a handle after a failed step: the same answer */
        assert_int_equal(npgpe_iteration(h), 0);
        double theta[D];
        uint64_t id;
        REFUSED(h, npgpe_sample(h, theta, &id), NPGPE_ESTATE); /* the batch is still complete */
        assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
        run_identical(h, 0.0);
        assert_int_equal(npgpe_step(h), NPGPE_OK); /* usable again */
        npgpe_destroy(h);
    }
}

static void test_singular_hessian_estimate_is_floored_to_a_finite_ascent_step(void **state)
{
    (void)state;
    /* Returns linear in theta_0 only: no curvature anywhere. */
    asked a;
    npgpe *h = fresh_asking(NPGPE_NEWTON, &a, BATCH);
    for (size_t i = 0; i < BATCH; ++i)
        assert_int_equal(npgpe_report_return(h, a.id[i], a.theta[i][0]), NPGPE_OK);
    assert_int_equal(npgpe_step(h), NPGPE_OK);
    double mu[D];
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    for (size_t i = 0; i < D; ++i)
        assert_true(isfinite(mu[i]));
    int modified = 0;
    assert_int_equal(npgpe_get_hessian_modified(h, &modified), NPGPE_OK);
    npgpe_destroy(h);
}

static void test_a_step_that_would_leave_the_range_is_enumeric_and_changes_nothing(void **state)
{
    (void)state;
    npgpe *h = fresh(NPGPE_PGPE);
    assert_int_equal(npgpe_set_step_size(h, 1e300), NPGPE_OK);
    asked a = {.n = 0};
    ask(h, &a, BATCH);
    for (size_t i = 0; i < BATCH; ++i)
        assert_int_equal(npgpe_report_return(h, a.id[i], 1e300 * a.theta[i][0]), NPGPE_OK);
    REFUSED(h, npgpe_step(h), NPGPE_ENUMERIC);
    assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
    npgpe_destroy(h);
}

int main(void)
{
    const char *env = getenv("NPGPE_PRINT_MISUSE");
    print_messages = env && env[0] == '1';
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_refuses_bad_arguments),
        cmocka_unit_test(test_null_handle_is_einval_everywhere),
        cmocka_unit_test(test_null_buffers_are_einval_and_change_nothing),
        cmocka_unit_test(test_setters_refuse_values_outside_their_domain),
        cmocka_unit_test(test_regression_on_a_small_batch_without_reuse_is_refused),
        cmocka_unit_test(test_antithetic_layouts_that_cannot_pair_are_refused),
        cmocka_unit_test(test_setters_after_sampling_started_are_estate),
        cmocka_unit_test(test_asking_past_the_batch_or_the_pending_bound_is_estate),
        cmocka_unit_test(test_telling_an_id_that_is_not_pending_is_eunknown_id),
        cmocka_unit_test(test_non_finite_returns_are_enumeric_and_the_sample_stays_pending),
        cmocka_unit_test(test_step_before_the_batch_is_complete_is_estate),
        cmocka_unit_test(test_identical_returns_give_a_zero_step_or_enumeric_never_a_random_one),
        cmocka_unit_test(test_singular_hessian_estimate_is_floored_to_a_finite_ascent_step),
        cmocka_unit_test(test_a_step_that_would_leave_the_range_is_enumeric_and_changes_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
