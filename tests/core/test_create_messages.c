/* The validate twins of the create functions: the same verdict as create,
 * a reason that names the argument, "" for accepted arguments, and a message
 * truncated to the caller's buffer. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <string.h>

#include <npgpe.h>

static void test_validate_create_accepts_what_create_accepts_with_an_empty_reason(void **state)
{
    (void)state;
    const double mu[2] = {0, 0}, sigma[2] = {1, 1};
    char msg[64] = "untouched";
    assert_int_equal(npgpe_validate_create(NPGPE_NEWTON, 2, mu, sigma, 4, 1, msg, sizeof msg), NPGPE_OK);
    assert_string_equal(msg, "");
    assert_int_equal(npgpe_validate_create(NPGPE_NEWTON, 2, mu, sigma, 4, 1, NULL, 0), NPGPE_OK);
}

static void test_the_reason_names_the_argument_and_is_truncated_to_the_buffer(void **state)
{
    (void)state;
    const double mu[2] = {0, NAN}, sigma[2] = {1, -1}, ok[2] = {0, 0};
    char msg[256];
    assert_int_equal(npgpe_validate_create(NPGPE_NEWTON, 2, mu, sigma, 4, 1, msg, sizeof msg), NPGPE_EINVAL);
    assert_non_null(strstr(msg, "mean0[1]"));
    assert_int_equal(npgpe_validate_create(NPGPE_NEWTON, 2, ok, sigma, 4, 1, msg, sizeof msg), NPGPE_EINVAL);
    assert_non_null(strstr(msg, "sigma[1]"));
    assert_int_equal(npgpe_validate_create((npgpe_method)7, 2, ok, sigma, 4, 1, msg, sizeof msg), NPGPE_EINVAL);
    assert_non_null(strstr(msg, "method 7"));
    char tiny[6] = "xxxxx";
    assert_int_equal(npgpe_validate_create(NPGPE_NEWTON, 0, ok, ok, 4, 1, tiny, sizeof tiny), NPGPE_EINVAL);
    assert_string_equal(tiny, "dim m"); /* "dim must be at least 1", 5 bytes and its NUL */
}

static void test_lqr_and_quadrotor_twins_name_the_argument(void **state)
{
    (void)state;
    const double A[1] = {1}, B[1] = {1}, Q[1] = {1}, R[1] = {1}, x0[1] = {10}, Rneg[1] = {-1};
    const double Qns[4] = {1, 2, 0, 1}, A2[4] = {1, 0, 0, 1}, B2[2] = {1, 1}, x2[2] = {1, 1};
    char msg[256];
    npgpe_lqr *q = (npgpe_lqr *)msg;
    const struct {
        npgpe_status s;
        const char *needle;
        size_t n;
        const double *A, *B, *Q, *R, *x0;
        double gamma;
        size_t horizon;
    } cases[] = {
        {NPGPE_OK, "", 1, A, B, Q, R, x0, 0.9, 30},
        {NPGPE_EINVAL, "n (states)", 0, A, B, Q, R, x0, 0.9, 30},
        {NPGPE_EINVAL, "B is NULL", 1, A, NULL, Q, R, x0, 0.9, 30},
        {NPGPE_EINVAL, "x0 is NULL", 1, A, B, Q, R, NULL, 0.9, 30},
        {NPGPE_EINVAL, "gamma", 1, A, B, Q, R, x0, 2.0, 30},
        {NPGPE_EINVAL, "horizon", 1, A, B, Q, R, x0, 0.9, 0},
        {NPGPE_EINVAL, "R is not positive definite", 1, A, B, Q, Rneg, x0, 0.9, 30},
        {NPGPE_EINVAL, "Q is not symmetric", 2, A2, B2, Qns, R, x2, 0.9, 30},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        const npgpe_status v = npgpe_lqr_validate_create(cases[k].n, 1, cases[k].A, cases[k].B, cases[k].Q,
                                                         cases[k].R, cases[k].x0, cases[k].gamma,
                                                         cases[k].horizon, msg, sizeof msg);
        const npgpe_status c = npgpe_lqr_create(&q, cases[k].n, 1, cases[k].A, cases[k].B, cases[k].Q,
                                                cases[k].R, cases[k].x0, cases[k].gamma, cases[k].horizon);
        assert_int_equal(v, cases[k].s);
        assert_int_equal(c, cases[k].s);
        if (cases[k].s == NPGPE_OK)
            assert_string_equal(msg, "");
        else if (!strstr(msg, cases[k].needle))
            fail_msg("case %zu: \"%s\" does not say \"%s\"", k, msg, cases[k].needle);
        assert_true((q != NULL) == (c == NPGPE_OK));
        npgpe_lqr_destroy(q);
    }
    assert_int_equal(npgpe_quadrotor_validate_create((npgpe_distance)9, msg, sizeof msg), NPGPE_EINVAL);
    assert_non_null(strstr(msg, "distance"));
    assert_int_equal(npgpe_quadrotor_validate_create(NPGPE_DISTANCE_L1, msg, sizeof msg), NPGPE_OK);
    assert_string_equal(msg, "");
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_validate_create_accepts_what_create_accepts_with_an_empty_reason),
    cmocka_unit_test(test_the_reason_names_the_argument_and_is_truncated_to_the_buffer),
    cmocka_unit_test(test_lqr_and_quadrotor_twins_name_the_argument),
)
