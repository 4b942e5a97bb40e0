/* The n x m LQR rollout: npgpe_lqr_return equals the textbook loop written
 * here (undiscounted state x_t, weight gamma^t, long double sums), for random
 * systems of several shapes, and it allocates nothing, counted by
 * tests/reliability's interposing allocation counter. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>
#include "../test_main.h"

#include "alloc_counter.h"
#include "npgpe.h"

enum { MAX_N = 12, MAX_M = 5 };

typedef struct {
    size_t n, m, T;
    double gamma;
    double A[MAX_N * MAX_N], B[MAX_N * MAX_M], Q[MAX_N * MAX_N], R[MAX_M * MAX_M], x0[MAX_N];
    double K[MAX_M * MAX_N];
} lqr_case;

static uint64_t rng_state = 0x9e3779b97f4a7c15u;

/* Uniform in [-1, 1) (splitmix64): the test's own generator. */
static double uniform(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-52 - 1.0;
}

/* S = L L^T + shift I, row-major: symmetric positive (semi-)definite. */
static void random_spd(size_t n, double shift, double *S)
{
    double L[MAX_N * MAX_N];
    for (size_t i = 0; i < n * n; ++i)
        L[i] = uniform();
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j) {
            double s = i == j ? shift : 0.0;
            for (size_t k = 0; k < n; ++k)
                s += L[i * n + k] * L[j * n + k];
            S[i * n + j] = s;
        }
}

/* A scaled to spectral radius below about 0.9 by its Frobenius norm, so that
 * the returns stay in range for any small gain. */
static lqr_case random_case(size_t n, size_t m, size_t T, double gamma)
{
    lqr_case c = {.n = n, .m = m, .T = T, .gamma = gamma};
    double fro = 0.0;
    for (size_t i = 0; i < n * n; ++i) {
        c.A[i] = uniform();
        fro += c.A[i] * c.A[i];
    }
    for (size_t i = 0; i < n * n; ++i)
        c.A[i] *= 0.9 / sqrt(fro);
    for (size_t i = 0; i < n * m; ++i)
        c.B[i] = uniform();
    random_spd(n, 0.0, c.Q);
    random_spd(m, 0.5, c.R);
    for (size_t i = 0; i < n; ++i)
        c.x0[i] = 3.0 * uniform();
    for (size_t i = 0; i < m * n; ++i)
        c.K[i] = 0.2 * uniform();
    return c;
}

/* The definition: x_{t+1} = A x_t + B K x_t, J = -sum_t gamma^t (x^T Q x + u^T R u). */
static double textbook_return(const lqr_case *c)
{
    const size_t n = c->n, m = c->m;
    long double x[MAX_N], u[MAX_M], next[MAX_N], J = 0.0L, w = 1.0L;
    for (size_t i = 0; i < n; ++i)
        x[i] = c->x0[i];
    for (size_t t = 0; t < c->T; ++t) {
        for (size_t i = 0; i < m; ++i) {
            u[i] = 0.0L;
            for (size_t j = 0; j < n; ++j)
                u[i] += c->K[i * n + j] * x[j];
        }
        long double r = 0.0L;
        for (size_t i = 0; i < n; ++i)
            for (size_t j = 0; j < n; ++j)
                r += x[i] * c->Q[i * n + j] * x[j];
        for (size_t i = 0; i < m; ++i)
            for (size_t j = 0; j < m; ++j)
                r += u[i] * c->R[i * m + j] * u[j];
        J -= w * r;
        w *= c->gamma;
        for (size_t i = 0; i < n; ++i) {
            next[i] = 0.0L;
            for (size_t j = 0; j < n; ++j)
                next[i] += c->A[i * n + j] * x[j];
            for (size_t j = 0; j < m; ++j)
                next[i] += c->B[i * m + j] * u[j];
        }
        for (size_t i = 0; i < n; ++i)
            x[i] = next[i];
    }
    return (double)J;
}

static npgpe_lqr *create(const lqr_case *c)
{
    npgpe_lqr *q = NULL;
    assert_int_equal(npgpe_lqr_create(&q, c->n, c->m, c->A, c->B, c->Q, c->R, c->x0, c->gamma, c->T),
                     NPGPE_OK);
    return q;
}

static void rollout_matches_textbook_loop_for_every_shape(void **state)
{
    (void)state;
    static const size_t shapes[][2] = {{1, 1}, {2, 1}, {1, 3}, {3, 2}, {6, 2}, {12, 5}};
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; ++s)
        for (int rep = 0; rep < 20; ++rep) {
            const double gamma = rep % 2 ? 0.95 : 1.0;
            const lqr_case c = random_case(shapes[s][0], shapes[s][1], 30 + (size_t)rep, gamma);
            npgpe_lqr *q = create(&c);
            double ret = 0.0;
            assert_int_equal(npgpe_lqr_return(q, c.K, &ret), NPGPE_OK);
            const double want = textbook_return(&c);
            /* The rewards have one sign, so there is no cancellation;
             * 1e-12 relative (about 4500 ulps) leaves room for the double
             * rounding of T <= 49 steps. */
            assert_true(fabs(ret - want) <= 1e-12 * fabs(want));
            npgpe_lqr_destroy(q);
        }
}

static void rollout_allocates_nothing(void **state)
{
    (void)state;
    const lqr_case cases[] = {random_case(1, 1, 30, 0.95), random_case(3, 2, 30, 0.95),
                              random_case(12, 5, 200, 1.0)};
    npgpe_lqr *q[3];
    double ret = 0.0, bad[MAX_M * MAX_N];
    for (int k = 0; k < 3; ++k) {
        q[k] = create(&cases[k]);
        assert_int_equal(npgpe_lqr_return(q[k], cases[k].K, &ret), NPGPE_OK); /* warm-up */
    }
    for (size_t i = 0; i < MAX_M * MAX_N; ++i)
        bad[i] = 100.0; /* a diverging gain: the saturated path */
    assert_true(alloc_counter_works());
    alloc_counter_start();
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 100; ++i)
            assert_int_equal(npgpe_lqr_return(q[k], cases[k].K, &ret), NPGPE_OK);
    assert_int_equal(npgpe_lqr_return(q[2], bad, &ret), NPGPE_OK);
    const alloc_counts c = alloc_counter_stop();
    assert_true(ret == -DBL_MAX);
    assert_int_equal(c.allocations, 0);
    assert_int_equal(c.news, 0);
    for (int k = 0; k < 3; ++k)
        npgpe_lqr_destroy(q[k]);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(rollout_matches_textbook_loop_for_every_shape),
    cmocka_unit_test(rollout_allocates_nothing),
)
