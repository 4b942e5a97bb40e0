#include "helpers.h"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_randist.h>

quadratic quadratic_make(size_t dim)
{
    quadratic q = {0};
    double L[MAX_DIM * MAX_DIM] = {0};
    q.dim = dim;
    q.c = 50.0;
    for (size_t i = 0; i < dim; ++i) {
        q.theta_star[i] = 0.3 * (double)i - 0.5;
        for (size_t j = 0; j <= i; ++j)
            L[i * dim + j] = (i == j) ? 1.0 + 0.2 * (double)i : 0.1 * (double)(i + j + 1) / (double)dim;
    }
    for (size_t i = 0; i < dim; ++i)
        for (size_t j = 0; j < dim; ++j) {
            double s = (i == j) ? 0.5 : 0.0;
            for (size_t k = 0; k < dim; ++k)
                s += L[i * dim + k] * L[j * dim + k];
            q.M[i * dim + j] = s;
        }
    return q;
}

double quadratic_value(const quadratic *q, const double *theta)
{
    double s = 0.0;
    for (size_t i = 0; i < q->dim; ++i)
        for (size_t j = 0; j < q->dim; ++j)
            s += (theta[i] - q->theta_star[i]) * q->M[i * q->dim + j] * (theta[j] - q->theta_star[j]);
    return q->c - 0.5 * s;
}

noisy_quadratic noisy_make(const quadratic *q, unsigned long seed, double sd)
{
    noisy_quadratic n = {q, gsl_rng_alloc(gsl_rng_mt19937), sd};
    assert_non_null(n.rng);
    gsl_rng_set(n.rng, seed);
    return n;
}

void noisy_free(const noisy_quadratic *n) { gsl_rng_free(n->rng); }

double noisy_objective(const void *ctx, const double *theta)
{
    const noisy_quadratic *n = ctx;
    return quadratic_value(n->q, theta) + (n->sd > 0 ? gsl_ran_gaussian_ziggurat(n->rng, n->sd) : 0.0);
}

void quadratic_gradient(const quadratic *q, const double *mu, double *g)
{
    for (size_t i = 0; i < q->dim; ++i) {
        g[i] = 0.0;
        for (size_t j = 0; j < q->dim; ++j)
            g[i] -= q->M[i * q->dim + j] * (mu[j] - q->theta_star[j]);
    }
}

double quadratic_objective(const void *ctx, const double *theta) { return quadratic_value(ctx, theta); }

double lqr_return(double theta, double gamma)
{
    double x = 10.0, discount = 1.0, ret = 0.0;
    for (int t = 0; t < 30; ++t) {
        const double u = theta * x;
        ret += discount * (-x * x - u * u);
        x += u;
        discount *= gamma;
    }
    return ret;
}

npgpe *lqr_newton_handle(size_t batch, uint64_t seed)
{
    const double mu0 = LQR_MU0, sigma = 0.01;
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 1, &mu0, &sigma, batch, seed), NPGPE_OK);
    return h;
}

npgpe_status run_batch(npgpe *h, objective f, const void *ctx, double *thetas, double *rets)
{
    const size_t d = npgpe_dim(h), n = npgpe_batch_size(h);
    double theta[64];
    assert_true(d <= 64);
    for (size_t k = 0; k < n; ++k) {
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        const double r = f(ctx, theta);
        assert_int_equal(npgpe_report_return(h, id, r), NPGPE_OK);
        if (thetas)
            for (size_t i = 0; i < d; ++i)
                thetas[k * d + i] = theta[i];
        if (rets)
            rets[k] = r;
    }
    return npgpe_step(h);
}

void welford_add(welford *w, double x)
{
    w->n += 1;
    const double delta = x - w->mean;
    w->mean += delta / (double)w->n;
    w->m2 += delta * (x - w->mean);
}

double welford_variance(const welford *w) { return w->n > 1 ? w->m2 / (double)(w->n - 1) : 0.0; }
double welford_standard_error(const welford *w) { return sqrt(welford_variance(w) / (double)w->n); }

void assert_same_mean(const npgpe *a, const npgpe *b)
{
    double ma[64], mb[64];
    const size_t d = npgpe_dim(a);
    assert_true(d <= 64 && d == npgpe_dim(b));
    assert_int_equal(npgpe_get_mean(a, ma), NPGPE_OK);
    assert_int_equal(npgpe_get_mean(b, mb), NPGPE_OK);
    assert_memory_equal(ma, mb, d * sizeof *ma);
}

void assert_same_run(npgpe *a, npgpe *b, objective f, const void *ctx, int iterations)
{
    const size_t n = npgpe_dim(a) * npgpe_batch_size(a);
    assert_int_equal(npgpe_batch_size(b), npgpe_batch_size(a));
    double *ta = malloc(n * sizeof *ta), *tb = malloc(n * sizeof *tb);
    assert_true(ta && tb);
    for (int it = 0; it < iterations; ++it) {
        assert_int_equal(run_batch(a, f, ctx, ta, NULL), NPGPE_OK);
        assert_int_equal(run_batch(b, f, ctx, tb, NULL), NPGPE_OK);
        assert_memory_equal(ta, tb, n * sizeof *ta);
    }
    free(ta);
    free(tb);
    assert_same_mean(a, b);
}

npgpe_status run_phase(npgpe *h, objective f, const void *ctx, size_t *told)
{
    double theta[64];
    assert_true(npgpe_dim(h) <= 64);
    while (npgpe_asks_left(h) > 0) {
        uint64_t id;
        assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
        assert_int_equal(npgpe_report_return(h, id, f(ctx, theta)), NPGPE_OK);
        if (told)
            ++*told;
    }
    return npgpe_step(h);
}

size_t run_iteration(npgpe *h, objective f, const void *ctx)
{
    const size_t it = npgpe_iteration(h);
    size_t told = 0;
    for (int phases = 0; npgpe_iteration(h) == it; ++phases) {
        assert_true(phases < 1000);
        assert_int_equal(run_phase(h, f, ctx, &told), NPGPE_OK);
    }
    return told;
}
