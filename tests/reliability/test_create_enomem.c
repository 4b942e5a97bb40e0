#define _POSIX_C_SOURCE 200809L
/*
 * Every create function of npgpe.h and npgpe_models.h (npgpe_create,
 * npgpe_load, npgpe_lqr_create, npgpe_quadrotor_create), with its n-th
 * allocation made to fail for n = 1, 2, ... until it succeeds: each failure
 * is NPGPE_ENOMEM with *out set to NULL, leaks nothing, writes nothing to
 * stderr and never reaches the host's GSL error handler, which is still the
 * installed one afterwards. GSL's default handler would print "gsl: ...
 * Default GSL error handler invoked" and abort the test.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmocka.h>
#include "../test_main.h"
#include <gsl/gsl_errno.h>

#include <npgpe.h>

#include "alloc_counter.h"

static int host_handler_calls;

static void host_handler(const char *reason, const char *file, int line, int gsl_errno)
{
    (void)reason, (void)file, (void)line, (void)gsl_errno;
    ++host_handler_calls;
}

/* One create function under test: creates into *out, or destroys it. */
typedef npgpe_status (*create_fn)(void **out);
typedef void (*destroy_fn)(void *h);

static unsigned char checkpoint[8192];
static size_t checkpoint_len;

static npgpe_status create_optimizer(void **out)
{
    const double mean0[3] = {0, 1, 2}, sigma[3] = {1, 1, 1};
    return npgpe_create((npgpe **)out, NPGPE_NEWTON, 3, mean0, sigma, 10, 5);
}
static npgpe_status load_optimizer(void **out)
{
    return npgpe_load((npgpe **)out, checkpoint, checkpoint_len);
}
static void destroy_optimizer(void *h) { npgpe_destroy((npgpe *)h); }

static npgpe_status create_lqr(void **out)
{
    const double A[4] = {1, 0.2, -0.1, 0.9}, B[4] = {1, 0, 0.3, 1}, I[4] = {1, 0, 0, 1};
    const double x0[2] = {10, -5};
    return npgpe_lqr_create((npgpe_lqr **)out, 2, 2, A, B, I, I, x0, 0.95, 30);
}
static void destroy_lqr(void *h) { npgpe_lqr_destroy((npgpe_lqr *)h); }

static npgpe_status create_quadrotor(void **out)
{
    return npgpe_quadrotor_create((npgpe_quadrotor **)out, NPGPE_DISTANCE_L1);
}
static void destroy_quadrotor(void *h) { npgpe_quadrotor_destroy((npgpe_quadrotor *)h); }

/* Runs create with its n-th allocation failing, for every n until it
 * succeeds; stderr goes to a temporary file meanwhile. Returns the number of
 * allocations the successful create made. */
static unsigned long fail_each_allocation(create_fn create, destroy_fn destroy)
{
    /* Under a sanitizer nothing can be injected; under valgrind, whose
     * allocator replaces every malloc of the process, nothing is even seen. */
    void *probe = NULL;
    alloc_counter_start();
    const npgpe_status probed = create(&probe);
    const alloc_counts seen = alloc_counter_stop();
    if (probed == NPGPE_OK)
        destroy(probe);
    if (!alloc_counter_works() || !alloc_counter_fail_nth(0) || seen.allocations == 0) {
        print_message("allocation failures cannot be injected in this build (sanitizer or valgrind)\n");
        skip();
    }
    FILE *err = tmpfile();
    assert_non_null(err);
    fflush(stderr);
    const int saved_stderr = dup(STDERR_FILENO);
    assert_true(saved_stderr >= 0);
    assert_true(dup2(fileno(err), STDERR_FILENO) >= 0);
    gsl_error_handler_t *before = gsl_set_error_handler(&host_handler);
    host_handler_calls = 0;

    unsigned long n = 1;
    npgpe_status s = NPGPE_OK;
    int failed = 0;
    void *h = NULL;
    for (;; ++n) {
        h = &n; /* must be set to NULL on failure */
        alloc_counter_start();
        alloc_counter_fail_nth(n);
        s = create(&h);
        failed = alloc_counter_failed();
        alloc_counter_fail_nth(0);
        alloc_counter_stop();
        if (!failed || s != NPGPE_ENOMEM || h != NULL || alloc_counter_live() != 0)
            break;
    }
    const long live = alloc_counter_live();
    gsl_error_handler_t *after = gsl_set_error_handler(before);
    fflush(stderr);
    dup2(saved_stderr, STDERR_FILENO);
    close(saved_stderr);
    const long printed = ftell(err);
    fclose(err);

    if (failed) {
        print_message("allocation %lu failing gave status %d, handle %p, %ld blocks live\n", n,
                      (int)s, h, live);
        fail();
    }
    assert_int_equal(s, NPGPE_OK);
    assert_non_null(h);
    destroy(h);
    assert_int_equal(printed, 0);
    assert_int_equal(host_handler_calls, 0);
    assert_ptr_equal(after, &host_handler);
    return n - 1;
}

static void test_npgpe_create_under_allocation_failure_is_enomem_and_silent(void **state)
{
    (void)state;
    assert_true(fail_each_allocation(create_optimizer, destroy_optimizer) >= 3);
}

static void test_npgpe_load_under_allocation_failure_is_enomem_and_silent(void **state)
{
    (void)state;
    npgpe *h = NULL;
    assert_int_equal(create_optimizer((void **)&h), NPGPE_OK);
    assert_int_equal(npgpe_save(h, checkpoint, sizeof checkpoint, &checkpoint_len), NPGPE_OK);
    npgpe_destroy(h);
    assert_true(fail_each_allocation(load_optimizer, destroy_optimizer) >= 3);
}

static void test_npgpe_lqr_create_under_allocation_failure_is_enomem_and_silent(void **state)
{
    (void)state;
    assert_true(fail_each_allocation(create_lqr, destroy_lqr) >= 1);
}

/* GSL allocates the rk8pd integrator's workspaces in here; their failure
 * used to reach GSL's default handler and abort. */
static void test_npgpe_quadrotor_create_under_allocation_failure_is_enomem_and_silent(void **state)
{
    (void)state;
    assert_true(fail_each_allocation(create_quadrotor, destroy_quadrotor) >= 6);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_npgpe_create_under_allocation_failure_is_enomem_and_silent),
    cmocka_unit_test(test_npgpe_load_under_allocation_failure_is_enomem_and_silent),
    cmocka_unit_test(test_npgpe_lqr_create_under_allocation_failure_is_enomem_and_silent),
    cmocka_unit_test(test_npgpe_quadrotor_create_under_allocation_failure_is_enomem_and_silent),
)
