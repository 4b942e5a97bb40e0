/* The embedded example's guarantees: a reset restored from the checkpoint
 * slots continues on the uninterrupted run's trajectory bit for bit, a
 * damaged newest slot falls back to the older one, and the periods (asks,
 * tells, steps and checkpoint writes) allocate nothing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "alloc_counter.h"
#include "tuner.h"

#define PERIODS 1500
#define EVERY 4
#define MAX_ITERATIONS PERIODS

static tuner_storage storage;
static double reference[MAX_ITERATIONS + 1][TUNER_DIM]; /* mu after each iteration */
static size_t reference_iterations;

static void run_reference(void)
{
    tuner t;
    int stepped;
    memset(&storage, 0, sizeof storage);
    assert_int_equal(tuner_init(&t, &storage, EVERY, 7), NPGPE_OK);
    assert_int_equal(npgpe_get_mean(t.h, reference[0]), NPGPE_OK);
    for (int p = 0; p < PERIODS; ++p) {
        assert_int_equal(tuner_period(&t, &stepped), NPGPE_OK);
        if (stepped)
            assert_int_equal(npgpe_get_mean(t.h, reference[npgpe_iteration(t.h)]), NPGPE_OK);
    }
    reference_iterations = npgpe_iteration(t.h);
    tuner_destroy(&t);
}

/* Runs `reset_at` periods, resets, then as many periods as it takes to reach
 * the reference's last iteration, checking every mean on the way. */
static void run_with_reset(int reset_at, int damage_newest)
{
    tuner t;
    int stepped;
    memset(&storage, 0, sizeof storage);
    assert_int_equal(tuner_init(&t, &storage, EVERY, 7), NPGPE_OK);
    for (int p = 0; p < reset_at; ++p)
        assert_int_equal(tuner_period(&t, &stepped), NPGPE_OK);
    const size_t before = npgpe_iteration(t.h);
    size_t newest = before / EVERY * EVERY;
    assert_true(newest >= 2 * EVERY);
    if (damage_newest) {
        tuner_slot *s = storage.slot[0].serial > storage.slot[1].serial ? &storage.slot[0] : &storage.slot[1];
        s->blob[s->len / 2] ^= 0x10;
        newest -= EVERY;
    }
    assert_int_equal(tuner_restore(&t), NPGPE_OK);
    assert_int_equal(npgpe_iteration(t.h), newest);
    double mu[TUNER_DIM];
    assert_int_equal(npgpe_get_mean(t.h, mu), NPGPE_OK);
    assert_memory_equal(mu, reference[newest], sizeof mu);
    while (npgpe_iteration(t.h) < reference_iterations) {
        assert_int_equal(tuner_period(&t, &stepped), NPGPE_OK);
        if (stepped) {
            assert_int_equal(npgpe_get_mean(t.h, mu), NPGPE_OK);
            assert_memory_equal(mu, reference[npgpe_iteration(t.h)], sizeof mu);
        }
    }
    tuner_destroy(&t);
}

static void test_reset_continues_the_uninterrupted_trajectory(void **state)
{
    (void)state;
    run_reference();
    assert_true(reference_iterations > 4 * EVERY);
    /* The line search accepts no step that fails to improve the mean's return. */
    for (size_t i = 1; i <= reference_iterations; ++i)
        assert_true(tuner_episode_return(reference[i]) >= tuner_episode_return(reference[i - 1]));
    run_with_reset(PERIODS / 2 + 3, 0);
}

static void test_damaged_newest_slot_falls_back_to_the_older(void **state)
{
    (void)state;
    run_with_reset(PERIODS / 3 + 1, 1);
}

static void test_periods_allocate_nothing(void **state)
{
    (void)state;
    tuner t;
    int checkpoints = 0, stepped;
    assert_true(alloc_counter_works());
    memset(&storage, 0, sizeof storage);
    assert_int_equal(tuner_init(&t, &storage, EVERY, 11), NPGPE_OK);
    alloc_counter_start();
    for (int p = 0; p < PERIODS; ++p) {
        if (tuner_period(&t, &stepped) != NPGPE_OK)
            break;
        checkpoints += stepped && npgpe_iteration(t.h) % EVERY == 0;
    }
    const alloc_counts c = alloc_counter_stop();
    assert_true(checkpoints > 2);
    assert_int_equal(c.allocations, 0);
    assert_int_equal(c.news, 0);
    assert_int_equal(t.serial, (uint64_t)checkpoints);
    tuner_destroy(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reset_continues_the_uninterrupted_trajectory),
        cmocka_unit_test(test_damaged_newest_slot_falls_back_to_the_older),
        cmocka_unit_test(test_periods_allocate_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
