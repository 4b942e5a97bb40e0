/* The gradient and Hessian estimates of Eq. (2) and their baselines, checked
 * against an independent computation from the same samples, against the
 * closed-form gradient and Hessian of a quadratic (unbiasedness), and for the
 * variance reduction the optimal baselines promise (Theorem IV.1). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

#define MAX_BATCH 4096

typedef struct {
    npgpe_method method;
    int grad_baseline, hess_baseline, double_sampling, antithetic;
    int same_sample_baselines; /* Newton: npgpe_set_baseline_split(h, 0), the paper's estimator */
} config;

static npgpe *make(const config *c, size_t dim, const double *mu0, const double *sigma, size_t batch,
                   uint64_t seed)
{
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, c->method, dim, mu0, sigma, batch, seed), NPGPE_OK);
    assert_int_equal(npgpe_set_gradient_baseline(h, c->grad_baseline), NPGPE_OK);
    if (c->method == NPGPE_NEWTON) {
        assert_int_equal(npgpe_set_hessian_baseline(h, c->hess_baseline), NPGPE_OK);
        assert_int_equal(npgpe_set_double_sampling(h, c->double_sampling), NPGPE_OK);
        assert_int_equal(npgpe_set_baseline_split(h, !c->same_sample_baselines), NPGPE_OK);
    } else {
        assert_int_equal(npgpe_set_step_size(h, 0.01), NPGPE_OK);
    }
    assert_int_equal(npgpe_set_antithetic(h, c->antithetic), NPGPE_OK);
    return h;
}

/* Eq. (2) written out from the samples: which samples feed which estimate,
 * the optimal baselines b = sum R |w|^2 / sum |w|^2 (under double sampling
 * with split baselines each from the other half's samples), and the standard
 * error of each entry, sqrt(sample variance of w (R - b) / n). */
typedef struct {
    double grad[MAX_DIM], hess[MAX_DIM * MAX_DIM], b_grad, b_hess;
    double grad_se[MAX_DIM], hess_se[MAX_DIM * MAX_DIM];
} estimate;

static void score_terms(size_t d, const double *theta, const double *mu, const double *sigma, double *g,
                        double *G)
{
    for (size_t i = 0; i < d; ++i)
        g[i] = (theta[i] - mu[i]) / (sigma[i] * sigma[i]);
    for (size_t i = 0; i < d; ++i)
        for (size_t j = 0; j < d; ++j)
            G[i * d + j] = g[i] * g[j] - (i == j ? 1.0 / (sigma[i] * sigma[i]) : 0.0);
}

/* Unit u (a sample, or a mirrored pair): its score terms and its gradient
 * and Hessian returns (the sample's, or the pair difference and pair mean). */
static void unit_terms(const config *c, size_t d, size_t u, const double *thetas, const double *rets,
                       const double *mu, const double *sigma, double *g, double *G, double *rg,
                       double *rh)
{
    const size_t step = c->antithetic ? 2 : 1;
    score_terms(d, thetas + u * step * d, mu, sigma, g, G);
    *rg = c->antithetic ? 0.5 * (rets[2 * u] - rets[2 * u + 1]) : rets[u];
    *rh = c->antithetic ? 0.5 * (rets[2 * u] + rets[2 * u + 1]) : rets[u];
}

/* baseline_mode: 0 none, 1 optimal, 2 the plain mean of the returns used. */
static estimate independent_estimate(const config *c, size_t d, size_t batch, const double *thetas,
                                     const double *rets, const double *mu, const double *sigma,
                                     int grad_mode, int hess_mode)
{
    estimate e;
    memset(&e, 0, sizeof e);
    const size_t step = c->antithetic ? 2 : 1, units = batch / step;
    const int ds = c->method == NPGPE_NEWTON && c->double_sampling;
    const size_t g_end = ds ? units / 2 : units, h_begin = ds ? units / 2 : 0;
    const int split = ds && !c->same_sample_baselines;
    double sRww = 0, sww = 0, sR = 0, sG_R = 0, sG_ww = 0, sG_r = 0;
    double g[MAX_DIM], G[MAX_DIM * MAX_DIM];
    /* Returns per unit: the sample's, or the pair difference / pair mean. */
    for (size_t u = 0; u < units; ++u) {
        double rg, rh;
        unit_terms(c, d, u, thetas, rets, mu, sigma, g, G, &rg, &rh);
        double gg = 0, GG = 0;
        for (size_t i = 0; i < d; ++i)
            gg += g[i] * g[i];
        for (size_t i = 0; i < d * d; ++i)
            GG += G[i] * G[i];
        /* Under split baselines the gradient's baseline sums come from the
         * Hessian half and the other way round. */
        if (split ? u >= h_begin : u < g_end) { sRww += rg * gg; sww += gg; sR += rg; }
        if (split ? u < g_end : u >= h_begin) { sG_R += rh * GG; sG_ww += GG; sG_r += rh; }
    }
    const double ng = (double)g_end, nh = (double)(units - h_begin);
    const double nbg = split ? nh : ng, nbh = split ? ng : nh;
    const int gmode = c->antithetic ? 0 : grad_mode;
    e.b_grad = gmode == 1 ? sRww / sww : gmode == 2 ? sR / nbg : 0.0;
    e.b_hess = hess_mode == 1 ? sG_R / sG_ww : hess_mode == 2 ? sG_r / nbh : 0.0;
    for (size_t u = 0; u < units; ++u) {
        double rg, rh;
        unit_terms(c, d, u, thetas, rets, mu, sigma, g, G, &rg, &rh);
        if (u < g_end)
            for (size_t i = 0; i < d; ++i)
                e.grad[i] += g[i] * (rg - e.b_grad) / ng;
        if (c->method == NPGPE_NEWTON && u >= h_begin)
            for (size_t i = 0; i < d * d; ++i)
                e.hess[i] += G[i] * (rh - e.b_hess) / nh;
    }
    /* Second pass: the sample variance about the estimate just made. */
    for (size_t u = 0; u < units; ++u) {
        double rg, rh;
        unit_terms(c, d, u, thetas, rets, mu, sigma, g, G, &rg, &rh);
        if (u < g_end)
            for (size_t i = 0; i < d; ++i) {
                const double x = g[i] * (rg - e.b_grad) - e.grad[i];
                e.grad_se[i] += x * x;
            }
        if (c->method == NPGPE_NEWTON && u >= h_begin)
            for (size_t i = 0; i < d * d; ++i) {
                const double x = G[i] * (rh - e.b_hess) - e.hess[i];
                e.hess_se[i] += x * x;
            }
    }
    for (size_t i = 0; i < d; ++i)
        e.grad_se[i] = sqrt(e.grad_se[i] / (ng - 1.0) / ng);
    for (size_t i = 0; i < d * d; ++i)
        e.hess_se[i] = sqrt(e.hess_se[i] / (nh - 1.0) / nh);
    return e;
}

static void assert_close(double got, double want, double rel, const char *what)
{
    const double tol = rel * (fabs(want) + 1e-12);
    if (!(fabs(got - want) <= tol))
        fail_msg("%s: got %.17g, want %.17g (tolerance %.3g)", what, got, want, tol);
}

static const config configs[] = {
    {NPGPE_PGPE, 1, 1, 0, 0, 0},    {NPGPE_PGPE, 0, 1, 0, 0, 0},    {NPGPE_PGPE, 1, 1, 0, 1, 0},
    {NPGPE_NATURAL, 1, 1, 0, 0, 0}, {NPGPE_NATURAL, 1, 1, 0, 1, 0}, {NPGPE_NEWTON, 1, 1, 1, 0, 0},
    {NPGPE_NEWTON, 1, 0, 1, 0, 0},  {NPGPE_NEWTON, 0, 0, 1, 0, 0},  {NPGPE_NEWTON, 1, 1, 0, 0, 0},
    {NPGPE_NEWTON, 1, 1, 1, 1, 0},  {NPGPE_NEWTON, 1, 0, 0, 1, 0},  {NPGPE_NEWTON, 1, 1, 1, 0, 1},
    {NPGPE_NEWTON, 1, 1, 1, 1, 1},
};
#define NCONFIGS (sizeof configs / sizeof configs[0])

/* The library's estimates, baselines and step equal Eq. (2) and the update
 * rules evaluated here from the very samples it drew. */
static void test_estimates_match_equation_2(void **state)
{
    (void)state;
    static double thetas[MAX_BATCH * MAX_DIM], rets[MAX_BATCH];
    const size_t dims[] = {1, 3, 6};
    for (size_t di = 0; di < 3; ++di) {
        const size_t d = dims[di], batch = 64;
        quadratic q = quadratic_make(d);
        double mu0[MAX_DIM], sigma[MAX_DIM];
        for (size_t i = 0; i < d; ++i) {
            mu0[i] = q.theta_star[i] + 0.4;
            sigma[i] = 0.1 + 0.05 * (double)i;
        }
        for (size_t ci = 0; ci < NCONFIGS; ++ci) {
            const config *c = &configs[ci];
            npgpe *h = make(c, d, mu0, sigma, batch, 7 + ci);
            assert_int_equal(run_batch(h, quadratic_objective, &q, thetas, rets), NPGPE_OK);
            estimate e = independent_estimate(c, d, batch, thetas, rets, mu0, sigma, c->grad_baseline,
                                              c->hess_baseline);
            double grad[MAX_DIM], hess[MAX_DIM * MAX_DIM], mu1[MAX_DIM], bg, bh;
            assert_int_equal(npgpe_get_gradient(h, grad), NPGPE_OK);
            assert_int_equal(npgpe_get_baselines(h, &bg, &bh), NPGPE_OK);
            assert_int_equal(npgpe_get_mean(h, mu1), NPGPE_OK);
            assert_close(bg, e.b_grad, 1e-10, "gradient baseline");
            for (size_t i = 0; i < d; ++i)
                assert_close(grad[i], e.grad[i], 1e-8, "gradient");
            double grad_se[MAX_DIM], hess_se[MAX_DIM * MAX_DIM];
            assert_int_equal(npgpe_get_gradient_stderr(h, grad_se), NPGPE_OK);
            for (size_t i = 0; i < d; ++i)
                assert_close(grad_se[i], e.grad_se[i], 1e-7, "gradient standard error");
            if (c->method == NPGPE_PGPE)
                for (size_t i = 0; i < d; ++i)
                    assert_close(mu1[i], mu0[i] + 0.01 * e.grad[i], 1e-10, "PGPE step");
            if (c->method == NPGPE_NATURAL)
                for (size_t i = 0; i < d; ++i)
                    assert_close(mu1[i], mu0[i] + 0.01 * sigma[i] * sigma[i] * e.grad[i], 1e-10,
                                 "natural step");
            if (c->method == NPGPE_NEWTON) {
                assert_int_equal(npgpe_get_hessian(h, hess), NPGPE_OK);
                assert_close(bh, e.b_hess, 1e-10, "Hessian baseline");
                double scale = 0;
                for (size_t i = 0; i < d * d; ++i)
                    scale = fmax(scale, fabs(e.hess[i]));
                for (size_t i = 0; i < d * d; ++i)
                    assert_close(hess[i], e.hess[i], 1e-8 * scale / (fabs(e.hess[i]) + 1e-300), "Hessian");
                assert_int_equal(npgpe_get_hessian_stderr(h, hess_se), NPGPE_OK);
                for (size_t i = 0; i < d * d; ++i)
                    assert_close(hess_se[i], e.hess_se[i], 1e-7, "Hessian standard error");
            }
            npgpe_destroy(h);
        }
    }
}

/* Over many independent batches the estimates average to the closed-form
 * gradient -M (mu - theta*) and Hessian -M of the quadratic, with and without
 * baselines. The tolerance is 4.5 standard errors of the mean over the
 * replicates (plus a 1e-3 relative allowance for the O(1/N) bias of a baseline
 * estimated from the same samples). */
static void test_estimators_unbiased_on_quadratic(void **state)
{
    (void)state;
    const size_t dims[] = {1, 3, 6};
    const size_t replicates = 300, batch = 2000;
    for (size_t di = 0; di < 3; ++di) {
        const size_t d = dims[di];
        quadratic q = quadratic_make(d);
        double mu0[MAX_DIM], sigma[MAX_DIM], truth_g[MAX_DIM];
        for (size_t i = 0; i < d; ++i) {
            mu0[i] = q.theta_star[i] + 0.3 - 0.1 * (double)i;
            sigma[i] = 0.3;
        }
        quadratic_gradient(&q, mu0, truth_g);
        for (size_t ci = 0; ci < NCONFIGS; ++ci) {
            const config *c = &configs[ci];
            welford wg[MAX_DIM] = {{0}}, wh[MAX_DIM * MAX_DIM] = {{0}};
            for (size_t r = 0; r < replicates; ++r) {
                npgpe *h = make(c, d, mu0, sigma, batch, 1000 * ci + r + 1);
                assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
                double grad[MAX_DIM], hess[MAX_DIM * MAX_DIM];
                npgpe_get_gradient(h, grad);
                for (size_t i = 0; i < d; ++i)
                    welford_add(&wg[i], grad[i]);
                if (c->method == NPGPE_NEWTON) {
                    npgpe_get_hessian(h, hess);
                    for (size_t i = 0; i < d * d; ++i)
                        welford_add(&wh[i], hess[i]);
                }
                npgpe_destroy(h);
            }
            for (size_t i = 0; i < d; ++i) {
                const double tol = 4.5 * welford_standard_error(&wg[i]) + 1e-3 * fabs(truth_g[i]);
                if (fabs(wg[i].mean - truth_g[i]) > tol)
                    fail_msg("config %zu d=%zu: mean gradient[%zu] = %g, closed form %g, tolerance %g", ci,
                             d, i, wg[i].mean, truth_g[i], tol);
            }
            if (c->method == NPGPE_NEWTON)
                for (size_t i = 0; i < d * d; ++i) {
                    const double want = -q.M[i];
                    const double tol = 4.5 * welford_standard_error(&wh[i]) + 1e-3 * fabs(want);
                    if (fabs(wh[i].mean - want) > tol)
                        fail_msg("config %zu d=%zu: mean Hessian[%zu] = %g, closed form %g, tolerance %g",
                                 ci, d, i, wh[i].mean, want, tol);
                }
        }
    }
}

/* Theorem IV.1 and its gradient counterpart: on returns with a large offset
 * (c = 50), the optimal baselines give a smaller total variance than no
 * baseline and than the plain mean of the returns. The mean-baseline estimate
 * is computed here from the library's own samples. */
static void test_optimal_baselines_reduce_variance(void **state)
{
    (void)state;
    static double thetas[MAX_BATCH * MAX_DIM], rets[MAX_BATCH];
    const size_t d = 3, replicates = 300, batch = 200;
    quadratic q = quadratic_make(d);
    double mu0[MAX_DIM], sigma[MAX_DIM];
    for (size_t i = 0; i < d; ++i) {
        mu0[i] = q.theta_star[i] + 0.5;
        sigma[i] = 0.2;
    }
    const config c = {NPGPE_NEWTON, 1, 1, 0, 0, 0};
    welford w[3][MAX_DIM * MAX_DIM + MAX_DIM];
    memset(w, 0, sizeof w);
    for (size_t r = 0; r < replicates; ++r) {
        npgpe *h = make(&c, d, mu0, sigma, batch, r + 11);
        assert_int_equal(run_batch(h, quadratic_objective, &q, thetas, rets), NPGPE_OK);
        npgpe_destroy(h);
        for (int mode = 0; mode < 3; ++mode) {
            estimate e = independent_estimate(&c, d, batch, thetas, rets, mu0, sigma, mode, mode);
            for (size_t i = 0; i < d * d; ++i)
                welford_add(&w[mode][i], e.hess[i]);
            for (size_t i = 0; i < d; ++i)
                welford_add(&w[mode][d * d + i], e.grad[i]);
        }
    }
    double vh[3] = {0}, vg[3] = {0};
    for (int mode = 0; mode < 3; ++mode) {
        for (size_t i = 0; i < d * d; ++i)
            vh[mode] += welford_variance(&w[mode][i]);
        for (size_t i = 0; i < d; ++i)
            vg[mode] += welford_variance(&w[mode][d * d + i]);
    }
    /* Expectations agree whatever the baseline (Eq. 1): within 4.5 standard errors. */
    for (size_t i = 0; i < d * d + d; ++i) {
        const double se = sqrt(welford_variance(&w[0][i]) / replicates + welford_variance(&w[1][i]) / replicates);
        assert_true(fabs(w[0][i].mean - w[1][i].mean) < 4.5 * se);
    }
    print_message("total variance of H: none %.4g, mean %.4g, optimal %.4g\n", vh[0], vh[2], vh[1]);
    print_message("total variance of g: none %.4g, mean %.4g, optimal %.4g\n", vg[0], vg[2], vg[1]);
    assert_true(vh[1] < vh[0]);
    assert_true(vh[1] < vh[2]);
    assert_true(vg[1] < vg[0]);
    assert_true(vg[1] < vg[2]);
}

/* From a large antithetic batch, one Newton step on a quadratic lands on
 * theta*: with the odd terms cancelled the Hessian estimate has a relative
 * standard error of order |z|^2/sqrt(N) ~ 0.01 here, so the landing error is
 * bounded by a few percent of the starting distance. */
static void test_newton_step_lands_on_optimum(void **state)
{
    (void)state;
    const size_t dims[] = {1, 3, 6};
    for (size_t di = 0; di < 3; ++di) {
        const size_t d = dims[di];
        quadratic q = quadratic_make(d);
        double mu0[MAX_DIM], sigma[MAX_DIM], mu1[MAX_DIM];
        double dist0 = 0, dist1 = 0;
        for (size_t i = 0; i < d; ++i) {
            mu0[i] = q.theta_star[i] + 1.0 - 0.3 * (double)i;
            sigma[i] = 0.5;
            dist0 += (mu0[i] - q.theta_star[i]) * (mu0[i] - q.theta_star[i]);
        }
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, 200000, 5), NPGPE_OK);
        assert_int_equal(npgpe_set_antithetic(h, 1), NPGPE_OK);
        assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
        npgpe_get_mean(h, mu1);
        for (size_t i = 0; i < d; ++i)
            dist1 += (mu1[i] - q.theta_star[i]) * (mu1[i] - q.theta_star[i]);
        print_message("d=%zu: distance to theta* %.4f -> %.5f\n", d, sqrt(dist0), sqrt(dist1));
        assert_true(sqrt(dist1) < 0.05 * sqrt(dist0));
        npgpe_destroy(h);
    }
}

/* The reported standard errors against the spread of the estimates over
 * independent batches at the same mean: with R replicates the sample
 * standard deviation has a relative standard error of 1/sqrt(2 (R - 1))
 * (estimates that are means of hundreds of samples are close to normal), and
 * the mean of the reported errors is far tighter; 4.5 of those, plus 3 % for
 * the small-sample bias of a square root of a variance, bound the ratio. */
static void test_standard_errors_match_spread_over_batches(void **state)
{
    (void)state;
    const size_t d = 3, replicates = 400, batch = 400;
    quadratic q = quadratic_make(d);
    double mu0[MAX_DIM], sigma[MAX_DIM];
    for (size_t i = 0; i < d; ++i) {
        mu0[i] = q.theta_star[i] + 0.4;
        sigma[i] = 0.2 + 0.05 * (double)i;
    }
    const config cs[] = {{NPGPE_NEWTON, 1, 1, 1, 0, 0}, {NPGPE_NEWTON, 1, 1, 1, 1, 0}, {NPGPE_PGPE, 1, 1, 0, 0, 0}};
    for (size_t ci = 0; ci < 3; ++ci) {
        const config *c = &cs[ci];
        welford wg[MAX_DIM] = {{0}}, wh[MAX_DIM * MAX_DIM] = {{0}};
        double mean_se_g[MAX_DIM] = {0}, mean_se_h[MAX_DIM * MAX_DIM] = {0};
        for (size_t r = 0; r < replicates; ++r) {
            npgpe *h = make(c, d, mu0, sigma, batch, 500 + 10000 * ci + r);
            assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
            double g[MAX_DIM], se[MAX_DIM], H[MAX_DIM * MAX_DIM], seH[MAX_DIM * MAX_DIM];
            npgpe_get_gradient(h, g);
            npgpe_get_gradient_stderr(h, se);
            for (size_t i = 0; i < d; ++i) {
                welford_add(&wg[i], g[i]);
                mean_se_g[i] += se[i] / (double)replicates;
            }
            if (c->method == NPGPE_NEWTON) {
                npgpe_get_hessian(h, H);
                npgpe_get_hessian_stderr(h, seH);
                for (size_t i = 0; i < d * d; ++i) {
                    welford_add(&wh[i], H[i]);
                    mean_se_h[i] += seH[i] / (double)replicates;
                }
            }
            npgpe_destroy(h);
        }
        const double tol = 4.5 / sqrt(2.0 * (double)(replicates - 1)) + 0.03;
        for (size_t i = 0; i < d; ++i) {
            const double ratio = mean_se_g[i] / sqrt(welford_variance(&wg[i]));
            if (fabs(ratio - 1.0) > tol)
                fail_msg("config %zu: gradient[%zu] reported se / spread = %.3f, tolerance %.3f", ci, i, ratio, tol);
        }
        if (c->method == NPGPE_NEWTON)
            for (size_t i = 0; i < d * d; ++i) {
                const double ratio = mean_se_h[i] / sqrt(welford_variance(&wh[i]));
                if (fabs(ratio - 1.0) > tol)
                    fail_msg("config %zu: Hessian[%zu] reported se / spread = %.3f, tolerance %.3f", ci, i,
                             ratio, tol);
            }
    }
}

/* At N = 100 samples per estimate a baseline estimated from the samples it
 * corrects shrinks the estimates by O(1/N): on a quadratic with the optimal
 * baseline, E[g_n b] picks up the sample's own term R_n |g_n|^2 / sum |g|^2,
 * about 3/N of the gradient in one dimension (E z^4 / E z^2 = 3). Split
 * baselines (each half's from the other half) remove it: their mean over K
 * batches lies within 2 standard errors of the closed form, while the
 * same-sample estimator is further off than that (the test's power). The
 * gradient from plain samples, the Hessian from 50 mirrored pairs (whose pair
 * mean cancels the odd terms, so its bias is not hidden by noise). */
static void test_split_baselines_are_unbiased_at_100_samples(void **state)
{
    (void)state;
    const size_t d = 1, K = 6000;
    quadratic q = quadratic_make(d);
    double mu0[1] = {q.theta_star[0] + 0.3}, sigma[1] = {0.3}, truth_g[1];
    quadratic_gradient(&q, mu0, truth_g);
    const double truth_h = -q.M[0];
    for (int same = 0; same < 2; ++same) {
        welford wg = {0}, wh = {0};
        for (size_t r = 0; r < K; ++r) {
            /* Gradient: 100 samples (batch 200, double sampling). */
            config cg = {NPGPE_NEWTON, 1, 1, 1, 0, same};
            npgpe *h = make(&cg, d, mu0, sigma, 200, 77 + r);
            assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
            double g, H;
            npgpe_get_gradient(h, &g);
            welford_add(&wg, g);
            npgpe_destroy(h);
            /* Hessian: 50 pairs per half (batch 200, antithetic, double sampling). */
            config ch = {NPGPE_NEWTON, 1, 1, 1, 1, same};
            h = make(&ch, d, mu0, sigma, 200, 99991 + r);
            assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
            npgpe_get_hessian(h, &H);
            welford_add(&wh, H);
            npgpe_destroy(h);
        }
        const double zg = (wg.mean - truth_g[0]) / welford_standard_error(&wg);
        const double zh = (wh.mean - truth_h) / welford_standard_error(&wh);
        print_message("%s baselines: gradient x%.4f (%.1f se), Hessian x%.4f (%.1f se)\n",
                      same ? "same-sample" : "split", wg.mean / truth_g[0], zg, wh.mean / truth_h, zh);
        if (!same) {
            assert_true(fabs(zg) <= 2.0);
            assert_true(fabs(zh) <= 2.0);
        } else {
            assert_true(fabs(zg) > 2.0);
            assert_true(fabs(zh) > 2.0);
        }
    }
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_estimates_match_equation_2),
    cmocka_unit_test(test_estimators_unbiased_on_quadratic),
    cmocka_unit_test(test_optimal_baselines_reduce_variance),
    cmocka_unit_test(test_newton_step_lands_on_optimum),
    cmocka_unit_test(test_standard_errors_match_spread_over_batches),
    cmocka_unit_test(test_split_baselines_are_unbiased_at_100_samples),
)
