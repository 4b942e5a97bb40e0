#include "lqr_experiment.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const paper_lqr_domain paper_lqr_default_domain = {"default", "A = B = Q = R = 1", 1, 1, 1, 1};

size_t paper_lqr_runs_of(paper_setting s)
{
    return s == PAPER_FULL ? 100 : s == PAPER_MEDIUM ? 50 : 20;
}

npgpe_status paper_lqr_create(const paper_lqr_domain *d, npgpe_lqr **out)
{
    const double x0 = PAPER_LQR_X0;
    npgpe_status s = npgpe_lqr_create(out, 1, 1, &d->A, &d->B, &d->Q, &d->R, &x0,
                                      PAPER_LQR_GAMMA, PAPER_LQR_HORIZON);
    if (s != NPGPE_OK)
        fprintf(stderr, "npgpe_lqr_create(%s): %s\n", d->name, npgpe_status_string(s));
    return s;
}

void paper_lqr_experiment_init(paper_lqr_experiment *x, const paper_cli *cli)
{
    memset(x, 0, sizeof *x);
    pthread_mutex_init(&x->lock, NULL);
    x->seed = cli->seed;
    x->runs = paper_lqr_runs_of(cli->setting);
}

int paper_lqr_experiment_models(paper_lqr_experiment *x, const paper_lqr_domain *domains,
                                size_t n_domains, unsigned threads)
{
    x->lqr = calloc((size_t)threads * n_domains, sizeof *x->lqr);
    if (!x->lqr) {
        fprintf(stderr, "out of memory\n");
        return -1;
    }
    for (unsigned t = 0; t < threads; ++t)
        for (size_t d = 0; d < n_domains; ++d)
            if (paper_lqr_create(&domains[d], &x->lqr[t * n_domains + d]) != NPGPE_OK)
                return -1;
    return 0;
}

int paper_lqr_experiment_run(paper_lqr_experiment *x, size_t n, unsigned threads,
                             paper_task_fn fn, paper_monitor_fn monitor, void *ctx, char *times,
                             size_t times_len)
{
    free(x->results);
    free(x->seeds);
    x->results = calloc(n, sizeof *x->results);
    x->seeds = calloc(n, sizeof *x->seeds);
    if (!x->results || !x->seeds) {
        fprintf(stderr, "out of memory\n");
        return -1;
    }
    const double t0 = paper_now(), cpu0 = paper_cpu_seconds();
    const int rc = paper_parallel_for(n, 1, threads, fn, ctx, monitor, ctx);
    if (rc)
        return rc;
    paper_progress_done(&x->progress);
    if (times)
        paper_format_times(t0, cpu0, times, times_len);
    return 0;
}

void paper_lqr_experiment_free(paper_lqr_experiment *x, size_t n_domains, unsigned threads)
{
    if (x->lqr)
        for (size_t i = 0; i < (size_t)threads * n_domains; ++i)
            npgpe_lqr_destroy(x->lqr[i]);
    free(x->lqr);
    free(x->results);
    free(x->seeds);
    x->lqr = NULL;
    x->results = NULL;
    x->seeds = NULL;
}

npgpe_status paper_lqr_optimum(const paper_lqr_domain *d, double *theta_star)
{
    npgpe_lqr *q = NULL;
    npgpe_status s = paper_lqr_create(d, &q);
    if (s != NPGPE_OK)
        return s;
    s = npgpe_lqr_optimal_gain(q, theta_star);
    if (s != NPGPE_OK)
        fprintf(stderr, "npgpe_lqr_optimal_gain(%s): %s: %s\n", d->name, npgpe_status_string(s),
                npgpe_lqr_last_error(q));
    npgpe_lqr_destroy(q);
    return s;
}

static int lib_fail(npgpe *h, npgpe_status s, const char *what)
{
    if (s == NPGPE_OK)
        return 0;
    fprintf(stderr, "%s: %s: %s\n", what, npgpe_status_string(s), npgpe_last_error(h));
    return 1;
}

static npgpe_status configure(npgpe *h, const paper_lqr_method *m)
{
    npgpe_status s = NPGPE_OK;
    if (m->method != NPGPE_NEWTON)
        s = npgpe_set_step_size(h, m->alpha);
    if (s == NPGPE_OK && m->hessian_baseline_none)
        s = npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE);
    if (s == NPGPE_OK && m->antithetic)
        s = npgpe_set_antithetic(h, 1);
    if (s == NPGPE_OK && m->paper_rule)
        s = npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER);
    if (s == NPGPE_OK && m->paper_rule)
        s = npgpe_set_baseline_split(h, 0);
    return s;
}

int paper_lqr_run(const paper_lqr_method *m, size_t batch, const npgpe_lqr *lqr, double theta_star,
                  uint64_t seed, size_t cap, int stop_at_convergence, paper_run_result *result,
                  double *trace)
{
    const double mu0 = PAPER_LQR_MU0, sigma = PAPER_LQR_SIGMA;
    npgpe *h = NULL;
    npgpe_status s = npgpe_create(&h, m->method, 1, &mu0, &sigma, batch, seed);
    if (s != NPGPE_OK) {
        fprintf(stderr, "npgpe_create(%s, batch %zu): %s\n", m->label, batch, npgpe_status_string(s));
        return -1;
    }
    if (lib_fail(h, configure(h, m), m->label)) {
        npgpe_destroy(h);
        return -1;
    }
    paper_run_result r = {PAPER_RUN_CAPPED, 0, 0, mu0};
    size_t first_hit = 0; /* the step that first reached the tolerance */
    if (trace) {
        trace[0] = mu0;
        for (size_t i = 1; i <= cap; ++i)
            trace[i] = NAN;
    }
    for (size_t it = 1; it <= cap; ++it) {
        for (size_t k = 0; k < batch; ++k) {
            double theta, ret;
            uint64_t id;
            if (lib_fail(h, npgpe_sample(h, &theta, &id), "npgpe_sample"))
                goto fail;
            s = npgpe_lqr_return(lqr, &theta, &ret);
            if (s != NPGPE_OK) {
                fprintf(stderr, "npgpe_lqr_return(%g): %s: %s\n", theta, npgpe_status_string(s),
                        npgpe_lqr_last_error(lqr));
                goto fail;
            }
            if (lib_fail(h, npgpe_report_return(h, id, ret), "npgpe_report_return"))
                goto fail;
        }
        s = npgpe_step(h);
        if (s == NPGPE_ENUMERIC) { /* the step would leave the finite range: diverged */
            r.outcome = PAPER_RUN_DIVERGED;
            r.iterations = it;
            break;
        }
        if (lib_fail(h, s, "npgpe_step"))
            goto fail;
        int modified = 0;
        npgpe_get_hessian_modified(h, &modified);
        r.modified += (size_t)modified;
        double mu;
        npgpe_get_mean(h, &mu);
        r.final_mean = mu;
        r.iterations = it;
        if (trace)
            trace[it] = mu;
        if (!isfinite(mu) || fabs(mu) > PAPER_LQR_DIVERGED) {
            r.outcome = PAPER_RUN_DIVERGED;
            if (trace)
                trace[it] = NAN;
            break;
        }
        if (!first_hit && fabs(mu - theta_star) < PAPER_LQR_TOLERANCE) {
            first_hit = it;
            if (stop_at_convergence)
                break;
        }
    }
    /* A traced run that reached the tolerance and diverged later stays diverged. */
    if (first_hit && r.outcome != PAPER_RUN_DIVERGED) {
        r.outcome = PAPER_RUN_CONVERGED;
        r.iterations = first_hit;
    }
    *result = r;
    npgpe_destroy(h);
    return 0;
fail:
    npgpe_destroy(h);
    return -1;
}

static double closed_form(const npgpe_lqr *lqr, double theta)
{
    double j = NAN;
    npgpe_lqr_closed_form_return(lqr, &theta, &j);
    return j;
}

long paper_lqr_exact_iterations(const paper_lqr_method *m, const npgpe_lqr *lqr,
                                double theta_star, size_t cap)
{
    const double h = 1e-5;
    double mu = PAPER_LQR_MU0;
    for (size_t it = 1; it <= cap; ++it) {
        const double jp = closed_form(lqr, mu + h), j0 = closed_form(lqr, mu),
                     jm = closed_form(lqr, mu - h);
        const double d1 = (jp - jm) / (2 * h), d2 = (jp - 2 * j0 + jm) / (h * h);
        switch (m->method) {
        case NPGPE_PGPE: mu += m->alpha * d1; break;
        case NPGPE_NATURAL: mu += m->alpha * PAPER_LQR_SIGMA * PAPER_LQR_SIGMA * d1; break;
        case NPGPE_NEWTON: mu -= d1 / -fabs(d2); break;
        }
        if (!isfinite(mu) || fabs(mu) > PAPER_LQR_DIVERGED)
            return -1;
        if (fabs(mu - theta_star) < PAPER_LQR_TOLERANCE)
            return (long)it;
    }
    return -1;
}
