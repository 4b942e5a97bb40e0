/*
 * npgpe-figure2: Figure 2 of the paper, robustness to the domain. The mean
 * mu against iterations for PGPE, natural PGPE and both N-PGPE variants on
 * three versions of the scalar LQR, with the step sizes chosen on the default
 * domain kept unchanged. See --help.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "lqr_experiment.h"
#include "paper_common.h"

enum { N_DOMAINS = 3 };
static const paper_lqr_domain domains[N_DOMAINS] = {
    {"default", "default A = B = Q = R = 1", 1, 1, 1, 1},
    {"reward_x2", "reward doubled Q = R = 2", 1, 1, 2, 2},
    {"contractive", "contractive dynamics A = 0.5", 0.5, 1, 1, 1},
};

enum { M_PGPE_PAPER, M_PGPE_TUNED, M_NAT, M_BH, M_B0, N_METHODS };
#define RETURNS_PER_STEP 2000
static const paper_lqr_method methods[N_METHODS] = {
    {"PGPE α=1e-3 (paper)", "pgpe_paper", NPGPE_PGPE, 0, 0, 1e-3, 1, 0},
    {"PGPE α=" PAPER_PGPE_ALPHA_TUNED_TEXT " (Table I)", "pgpe_tuned", NPGPE_PGPE, 0, 0,
     PAPER_PGPE_ALPHA_TUNED, 1, 0},
    {"natural PGPE α=0.5", "natural_0.5", NPGPE_NATURAL, 0, 0, 0.5, 1, 0},
    {"N-PGPE(b_H*)", "npgpe_bh", NPGPE_NEWTON, 0, 0, 0, 2, 0},
    {"N-PGPE(0)", "npgpe_0", NPGPE_NEWTON, 1, 0, 0, 2, 0},
};
#define SEED_LABEL 200

static const char usage[] =
    "npgpe-figure2 — Figure 2 of the paper: mu against iterations on three LQR domains.\n"
    "\n"
    "Scalar LQR x' = A x + B u, u = theta x, r = -Q x^2 - R u^2, x0 = 10, one 30-step\n"
    "episode per policy, gamma = 0.95, sigma = 0.01, mu0 = -0.1, on three domains:\n"
    "  default       A = B = Q = R = 1            theta* = -0.6037\n"
    "  reward x2     Q = R = 2                    theta* = -0.6037 (same optimum, gradient x2)\n"
    "  contractive   A = 0.5 (slower-growing state; the paper's changed system is not given)\n"
    "2000 returns per step for every method (Newton: 1000 for the gradient and 1000 for\n"
    "the Hessian, double sampling). Step sizes fixed on the default domain and kept:\n"
    "  PGPE alpha = 1e-3 (the paper's value), PGPE alpha = " PAPER_PGPE_ALPHA_TUNED_TEXT
    " (tuned once for Table I),\n"
    "  natural PGPE alpha = 0.5 (mu += alpha Sigma grad); N-PGPE(b_H*) and N-PGPE(0) have none.\n"
    "All gradients use the optimal baseline.\n"
    "\n"
    "Settings (iterations, runs per method and domain):\n"
    "  --quick   200 iterations, 20 runs\n"
    "  --medium  200 iterations, 50 runs\n"
    "  --full    200 iterations, 100 runs (the paper shows one run)\n"
    "Run 0 is the plotted explanatory run (as the paper's single run); the shaded band\n"
    "is the 10-90% range of the runs still finite. Converged = |mu - theta*| < 0.01.\n"
    "Program flags: --runs R, --iterations I override the setting.\n"
    "Seeds: run r of method m on domain k has seed splitmix(seed, 200 + m, k, r).\n"
    "Output (in --out, default out/figure2): figure2.md, figure2.csv (mu per iteration:\n"
    "run 0, quantiles, share diverged), figure2_runs.csv (one row per run), figure2.png.\n"
    "\n";

typedef struct {
    paper_lqr_experiment base; /* seed, runs, models, results, lock, progress */
    size_t iterations;
    double theta_star[N_DOMAINS];
    double *traces;            /* [domain][method][run][iterations + 1] */
    size_t done;
} experiment;

static size_t n_tasks(const experiment *e) { return N_DOMAINS * N_METHODS * e->base.runs; }

static int run_task(void *ctx, size_t task, unsigned thread)
{
    experiment *e = ctx;
    const size_t run = task % e->base.runs, m = (task / e->base.runs) % N_METHODS,
                 d = task / (e->base.runs * N_METHODS);
    const uint64_t seed = paper_derive_seed(e->base.seed, SEED_LABEL + m, d, run);
    e->base.seeds[task] = seed;
    const paper_lqr_method *pm = &methods[m];
    if (paper_lqr_run(pm, RETURNS_PER_STEP, e->base.lqr[thread * N_DOMAINS + d], e->theta_star[d], seed,
                      e->iterations, 0, &e->base.results[task],
                      &e->traces[task * (e->iterations + 1)]))
        return -1;
    pthread_mutex_lock(&e->base.lock);
    e->done++;
    pthread_mutex_unlock(&e->base.lock);
    return 0;
}

static void monitor(void *ctx, size_t done, int final)
{
    experiment *e = ctx;
    const double frac = (double)done / (double)n_tasks(e);
    paper_progress_print(&e->base.progress, frac, final, "runs %zu/%zu (%zu iterations each, %d returns "
                         "per step)", done, n_tasks(e), e->iterations, RETURNS_PER_STEP);
}

static double quantile(const double *sorted, size_t n, double q)
{
    if (n == 0)
        return NAN;
    const double pos = q * (double)(n - 1);
    const size_t i = (size_t)pos;
    return i + 1 < n ? sorted[i] + (pos - (double)i) * (sorted[i + 1] - sorted[i]) : sorted[n - 1];
}

int main(int argc, char **argv)
{
    const char *runs_text = NULL, *iter_text = NULL;
    const paper_option extra[] = {{"--runs", &runs_text, NULL}, {"--iterations", &iter_text, NULL}};
    paper_cli cli;
    int rc = paper_parse_cli(argc, argv, usage, "out/figure2", extra, 2, &cli);
    if (rc)
        return rc > 0 ? 0 : 2;
    experiment e;
    memset(&e, 0, sizeof e);
    paper_lqr_experiment_init(&e.base, &cli);
    e.iterations = 200;
    if (runs_text && paper_parse_size("--runs", runs_text, 1, 100000, &e.base.runs))
        return 2;
    if (iter_text && paper_parse_size("--iterations", iter_text, 1, 100000, &e.iterations))
        return 2;
    if (paper_mkdir_p(cli.out))
        return 1;
    for (int d = 0; d < N_DOMAINS; ++d)
        if (paper_lqr_optimum(&domains[d], &e.theta_star[d]))
            return 1;
    if (paper_lqr_experiment_models(&e.base, domains, N_DOMAINS, cli.threads))
        return 1;
    const size_t nt = n_tasks(&e), len = e.iterations + 1;
    e.traces = malloc(nt * len * sizeof *e.traces);
    if (!e.traces) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    paper_progress_init(&e.base.progress, "npgpe-figure2");
    fprintf(stderr, "[npgpe-figure2] setting %s, master seed %llu, %u threads, theta* = %.6f, "
            "%.6f, %.6f\n", paper_setting_name(cli.setting), (unsigned long long)cli.seed,
            cli.threads, e.theta_star[0], e.theta_star[1], e.theta_star[2]);
    char times[96];
    if (paper_lqr_experiment_run(&e.base, nt, cli.threads, run_task, monitor, &e, times,
                                 sizeof times))
        return 1;

    /* mu per iteration: run 0 and quantiles over the runs. */
    FILE *f = paper_open_out(cli.out, "figure2.csv");
    if (!f)
        return 1;
    fprintf(f, "domain,domain_text,theta_star,method,label,iteration,mu_run0,q10,q50,q90,"
            "diverged_share\n");
    double *col = malloc(e.base.runs * sizeof *col);
    for (int d = 0; d < N_DOMAINS; ++d)
        for (int m = 0; m < N_METHODS; ++m) {
            const size_t base = ((size_t)d * N_METHODS + (size_t)m) * e.base.runs;
            for (size_t it = 0; it < len; ++it) {
                size_t k = 0;
                for (size_t r = 0; r < e.base.runs; ++r) {
                    const double mu = e.traces[(base + r) * len + it];
                    if (isfinite(mu))
                        col[k++] = mu;
                }
                qsort(col, k, sizeof *col, paper_cmp_double);
                fprintf(f, "%s,\"%s\",%.6f,%s,\"%s\",%zu,%.8g,%.8g,%.8g,%.8g,%.4f\n",
                        domains[d].name, domains[d].text, e.theta_star[d], methods[m].key,
                        methods[m].label, it, e.traces[base * len + it], quantile(col, k, 0.1),
                        quantile(col, k, 0.5), quantile(col, k, 0.9),
                        (double)(e.base.runs - k) / (double)e.base.runs);
            }
        }
    free(col);
    fclose(f);

    f = paper_open_out(cli.out, "figure2_runs.csv");
    if (!f)
        return 1;
    fprintf(f, "domain,method,run,seed,outcome,iterations_to_tolerance,final_mean\n");
    static const char *outcome_name[] = {"converged", "not_converged", "diverged"};
    for (size_t task = 0; task < nt; ++task) {
        const size_t run = task % e.base.runs, m = (task / e.base.runs) % N_METHODS,
                     d = task / (e.base.runs * N_METHODS);
        const paper_run_result *r = &e.base.results[task];
        fprintf(f, "%s,%s,%zu,%llu,%s,", domains[d].name, methods[m].key, run,
                (unsigned long long)e.base.seeds[task], outcome_name[r->outcome]);
        if (r->outcome == PAPER_RUN_CONVERGED)
            fprintf(f, "%zu,", r->iterations);
        else
            fprintf(f, ",");
        fprintf(f, "%.10g\n", r->final_mean);
    }
    fclose(f);

    /* Summary table: per method and domain, runs that reached the tolerance. */
    paper_table t;
    paper_table_init(&t, 1 + N_DOMAINS);
    paper_table_cell(&t, 0, 0, "method (step size fixed on the default domain)");
    for (int d = 0; d < N_DOMAINS; ++d)
        paper_table_cell(&t, 0, (size_t)d + 1, "%s (θ* = %.4f)", domains[d].text, e.theta_star[d]);
    double *x = malloc(e.base.runs * sizeof *x);
    for (int m = 0; m < N_METHODS; ++m) {
        paper_table_cell(&t, (size_t)m + 1, 0, "%s", methods[m].label);
        for (int d = 0; d < N_DOMAINS; ++d) {
            const size_t base = ((size_t)d * N_METHODS + (size_t)m) * e.base.runs;
            size_t conv = 0, div = 0;
            for (size_t r = 0; r < e.base.runs; ++r) {
                const paper_run_result *res = &e.base.results[base + r];
                if (res->outcome == PAPER_RUN_CONVERGED)
                    x[conv++] = (double)res->iterations;
                div += res->outcome == PAPER_RUN_DIVERGED;
            }
            paper_stats s = paper_stats_of(x, conv);
            char text[128];
            int w = snprintf(text, sizeof text, "%zu/%zu", conv, e.base.runs);
            if (conv >= 2)
                w += snprintf(text + w, sizeof text - (size_t)w, " in %.1f ± %.1f it", s.mean, s.ci95);
            else if (conv == 1)
                w += snprintf(text + w, sizeof text - (size_t)w, " in %.0f it", s.mean);
            if (div)
                snprintf(text + w, sizeof text - (size_t)w, ", %zu diverged", div);
            paper_table_cell(&t, (size_t)m + 1, (size_t)d + 1, "%s", text);
        }
    }
    free(x);
    paper_text out = {0};
    paper_text_printf(&out, "### Figure 2 — robustness to the domain (%s setting)\n\n",
                      paper_setting_name(cli.setting));
    paper_table_render(&t, &out);
    paper_text_printf(&out,
        "\nRuns that reached |μ − θ*| < 0.01 within %zu iterations, out of %zu per cell, and the "
        "mean ± 95%% CI of the iterations they needed; diverged = the mean left the finite "
        "range (|μ| > 10³ or a step the library refused). Scalar LQR, x0 = 10, 30 steps, "
        "γ = 0.95, σ = 0.01, μ0 = −0.1, 2000 returns per step for every method (N-PGPE: 1000 "
        "for the gradient, 1000 for the Hessian). Step sizes fixed on the default domain: PGPE "
        "α = 10⁻³ (the paper's) and α = %s (tuned once for Table I), natural PGPE α = 0.5; "
        "N-PGPE has none. Master seed %llu, %u threads, %s.\n\n",
        e.iterations, e.base.runs, PAPER_PGPE_ALPHA_TUNED_TEXT, (unsigned long long)cli.seed,
        cli.threads, times);
    paper_emit(cli.out, "figure2.md", out.data);
    paper_text_free(&out);
    paper_table_free(&t);

    if (paper_plot(&cli, "figure2.py") == 0)
        fprintf(stderr, "[npgpe-figure2] wrote %s/figure2.png\n", cli.out);
    paper_lqr_experiment_free(&e.base, N_DOMAINS, cli.threads);
    free(e.traces);
    return 0;
}
