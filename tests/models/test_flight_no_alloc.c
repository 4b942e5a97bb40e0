/* A quadrotor flight allocates nothing: the GSL workspaces are made in
 * npgpe_quadrotor_create, so the hundreds of thousands of flights of an
 * experiment never touch the heap. Counted by tests/reliability's
 * interposing allocation counter. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>
#include "../test_main.h"

#include "alloc_counter.h"
#include "npgpe.h"

static void flights_do_not_allocate(void **state)
{
    (void)state;
    const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};
    const double diverging[6] = {1.0, 1.0, 80.0, 0.8, 0.8, 1.6};
    npgpe_quadrotor *q = NULL;
    assert_int_equal(npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L1), NPGPE_OK);
    size_t rows = 0;
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), NPGPE_OK);
    double *buf = malloc(rows * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS * sizeof *buf);
    assert_non_null(buf);
    double ret, s[12] = {0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}, ds[12];
    const double omega[4] = {225.0, 226.0, 225.0, 226.0};
    assert_int_equal(npgpe_quadrotor_return(q, rho0, &ret), NPGPE_OK); /* warm-up */

    assert_true(alloc_counter_works());
    alloc_counter_start();
    for (int i = 0; i < 3; ++i)
        assert_int_equal(npgpe_quadrotor_return(q, rho0, &ret), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_return(q, diverging, &ret), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_set_distance(q, NPGPE_DISTANCE_L2_SQUARED), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_trajectory(q, rho0, buf, rows, &rows, &ret), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_derivative(q, s, omega, ds), NPGPE_OK);
    assert_int_equal(npgpe_quadrotor_integrate(q, s, omega, 0.5), NPGPE_OK);
    const alloc_counts c = alloc_counter_stop();
    assert_int_equal(c.allocations, 0);
    assert_int_equal(c.news, 0);
    free(buf);
    npgpe_quadrotor_destroy(q);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(flights_do_not_allocate),
)
