/* The ask/tell/step loop with bounds and every stop criterion set, reading
 * npgpe_should_stop, npgpe_get_best and the bounded mean between asks,
 * allocates nothing (the counter of tests/reliability). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include <npgpe.h>

#include "alloc_counter.h"

static double objective(const double *theta)
{
    return -(theta[0] - 2.0) * (theta[0] - 2.0) - (theta[1] + 0.3) * (theta[1] + 0.3);
}

static void test_the_loop_with_bounds_and_stop_criteria_allocates_nothing(void **state)
{
    (void)state;
    /* The counter counts library calls: creating a handle allocates. */
    alloc_counter_start();
    const double mu0[2] = {0.5, 0.0}, sigma[2] = {0.3, 0.3}, lo[2] = {0.0, -1.0}, hi[2] = {1.0, INFINITY};
    npgpe *probe = NULL;
    assert_int_equal(npgpe_create(&probe, NPGPE_NEWTON, 2, mu0, sigma, 20, 1), NPGPE_OK);
    const int counting = alloc_counter_works() && alloc_counter_stop().allocations > 0;
    npgpe_destroy(probe);
    if (!counting)
        skip();
    for (int control = NPGPE_STEP_UNIT; control <= NPGPE_STEP_TRUST_REGION; ++control) {
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 2, mu0, sigma, 20, 2), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, (npgpe_step_control)control), NPGPE_OK);
        assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
        assert_int_equal(npgpe_set_max_evaluations(h, 600), NPGPE_OK);
        assert_int_equal(npgpe_set_target_return(h, 100.0), NPGPE_OK);
        assert_int_equal(npgpe_set_xtol(h, 1e-12), NPGPE_OK);
        double theta[2], best[2], mean[2], r;
        uint64_t id;
        alloc_counter_start();
        while (npgpe_should_stop(h) == NPGPE_STOP_NONE) {
            if (npgpe_asks_left(h) > 0) {
                assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
                assert_int_equal(npgpe_report_return(h, id, objective(theta)), NPGPE_OK);
                assert_int_equal(npgpe_get_best(h, best, &r), NPGPE_OK);
            } else if (npgpe_step(h) != NPGPE_OK) {
                npgpe_discard_batch(h);
            }
            npgpe_get_mean(h, mean);
            (void)npgpe_evaluations(h);
        }
        const alloc_counts a = alloc_counter_stop();
        if (a.allocations || a.frees || a.news || a.deletes)
            fail_msg("step control %d: %lu allocations, %lu frees, %lu new, %lu delete", control,
                     a.allocations, a.frees, a.news, a.deletes);
        assert_true(npgpe_evaluations(h) <= 600); /* the budget or another criterion ended it */
        npgpe_destroy(h);
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_the_loop_with_bounds_and_stop_criteria_allocates_nothing),
)
