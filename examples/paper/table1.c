/*
 * npgpe-table1: Table I of the paper, convergence speed on the scalar LQR,
 * with the library's optimizers and LQR model. See --help.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "lqr_experiment.h"
#include "paper_common.h"

#define N_SIZES_MAX 16

static const size_t paper_sizes[] = {100, 500, 1000, 5000, 10000, 20000};
#define N_PAPER_SIZES (sizeof paper_sizes / sizeof paper_sizes[0])

/* Table I of the paper: mean iterations and 95% half widths, 100 runs. */
static const double paper_bh[N_PAPER_SIZES][2] = {
    {29.7, 6.22}, {18.5, 4.59}, {15.7, 2.70}, {8.5, 2.23}, {5.8, 1.19}, {4.4, 0.07}};
static const double paper_b0[N_PAPER_SIZES][2] = {
    {271.5, 8.73}, {128.4, 6.21}, {99.0, 6.84}, {52.1, 3.91}, {37.4, 1.96}, {35.3, 4.37}};
static const double paper_nat[N_PAPER_SIZES][2] = {
    {11.66, 1.17}, {12.2, 0.66}, {12.34, 0.42}, {12.54, 0.16}, {12.58, 0.15}, {12.58, 0.14}};

enum { M_BH, M_B0, M_NAT, M_BH_ANTI, M_PGPE, M_BH_PAPER, N_METHODS };

/* Seed labels: method ids of the table, and of the step-size sweep. */
#define SEED_LABEL_TUNE 100

static const paper_lqr_method methods[N_METHODS] = {
    {"N-PGPE(b_H*)", "npgpe_bh", NPGPE_NEWTON, 0, 0, 0, 2, 0},
    {"N-PGPE(0)", "npgpe_0", NPGPE_NEWTON, 1, 0, 0, 2, 0},
    {"natural PGPE α=3", "natural_3", NPGPE_NATURAL, 0, 0, 3.0, 1, 0},
    {"N-PGPE(b_H*) antithetic", "npgpe_bh_antithetic", NPGPE_NEWTON, 0, 1, 0, 2, 0},
    {"PGPE α=" PAPER_PGPE_ALPHA_TUNED_TEXT, "pgpe_tuned", NPGPE_PGPE, 0, 0, PAPER_PGPE_ALPHA_TUNED, 1, 0},
    {"N-PGPE(b_H*) paper's step", "npgpe_bh_paper", NPGPE_NEWTON, 0, 0, 0, 2, 1},
};

static const double (*paper_column(int m))[2]
{
    switch (m) {
    case M_BH: return paper_bh;
    case M_B0: return paper_b0;
    case M_NAT: return paper_nat;
    }
    return NULL;
}

static const char usage[] =
    "npgpe-table1 — Table I of the paper: iterations to convergence on the scalar LQR.\n"
    "\n"
    "Domain: x' = x + u, u = theta x, r = -x^2 - u^2 (A = B = Q = R = 1), x0 = 10,\n"
    "one 30-step episode per policy, gamma = 0.95 (the paper's rho* = -0.6037 is the\n"
    "gamma = 0.95 optimum although its text says 0.99), search distribution N(mu, 0.01^2),\n"
    "mu0 = -0.1; a run converges at the first step with |mu - theta*| < 0.01\n"
    "(theta* = -0.603732 from npgpe_lqr_optimal_gain).\n"
    "\n"
    "N is the number of returns per estimate. Returns per step (the batch):\n"
    "  N-PGPE(b_H*), N-PGPE(0), N-PGPE(b_H*) antithetic   2N (double sampling: N for the\n"
    "                                                     gradient, N for the Hessian)\n"
    "  natural PGPE (alpha = 3, mu += alpha Sigma grad)   N\n"
    "  PGPE (alpha = " PAPER_PGPE_ALPHA_TUNED_TEXT ", mu += alpha grad)               N\n"
    "All with the optimal gradient baseline; N-PGPE(b_H*) with the optimal Hessian\n"
    "baseline, N-PGPE(0) with none; antithetic = mirrored pairs mu +- sigma z.\n"
    "PGPE's alpha was tuned once with --tune-pgpe; the paper's alpha = 3 for natural PGPE.\n"
    "\n"
    "Settings (runs per cell, N values, iteration cap):\n"
    "  --quick   20 runs, N in {100, 500, 1000, 5000, 10000, 20000}, cap 1000\n"
    "  --medium  50 runs, same N, cap 1000\n"
    "  --full    100 runs (the paper's), same N, cap 1000\n"
    "A run that reaches the cap (or diverges) counts as the cap in the mean, which is\n"
    "then a lower bound, and is reported.\n"
    "\n"
    "Program flags:\n"
    "  --runs R       override the runs per cell\n"
    "  --cap C        override the iteration cap\n"
    "  --sizes LIST   override N, comma-separated (e.g. 100,1000)\n"
    "  --tune-pgpe    instead of the table, sweep PGPE's alpha on {1e-5, 2e-5, 5e-5, 1e-4,\n"
    "                 2e-4, 5e-4, 1e-3} at N = 1000 (20 runs each, cap 1000) and print\n"
    "                 the mean iterations, to reproduce the tuning\n"
    "Seeds: run r of method m at N has seed splitmix(seed, m, N, r) (paper_derive_seed).\n"
    "Output (in --out, default out/table1): table1.md, table1.csv (one row per cell),\n"
    "table1_runs.csv (one row per run, with its seed), table1.png.\n"
    "\n";

typedef struct {
    paper_lqr_experiment base; /* seed, runs, models, results, lock, progress */
    size_t sizes[N_SIZES_MAX];
    size_t n_sizes, cap;
    int method_on[N_METHODS];
    double theta_star;
    /* progress */
    size_t done_runs, not_converged;
    size_t cell_runs[N_SIZES_MAX * 8];        /* finished runs per (size, method) */
    double cell_episodes[N_SIZES_MAX * 8];    /* their episodes */
    size_t last_size, last_method; /* cell of the last finished run */
    int any_done;
    /* the sweep */
    const paper_lqr_method *sweep;
    size_t n_sweep;
} experiment;

/* Iterations per run expected before any run of a cell has finished, for the
 * remaining-time estimate only: the paper's numbers, or the exact-derivative
 * limits. */
static double prior_iterations(int m, size_t n)
{
    const int pi = n == 100 ? 0 : n == 500 ? 1 : n == 1000 ? 2 : n == 5000 ? 3 : n == 10000 ? 4 : 5;
    switch (m) {
    case M_BH: case M_BH_PAPER: return paper_bh[pi][0];
    case M_B0: return paper_b0[pi][0];
    case M_BH_ANTI: return 6.0;
    default: return 23.0;
    }
}

static size_t task_methods(const experiment *e) { return e->sweep ? e->n_sweep : N_METHODS; }

static size_t task_count(const experiment *e) { return e->n_sizes * task_methods(e) * e->base.runs; }

static void task_split(const experiment *e, size_t task, size_t *si, size_t *mi, size_t *run)
{
    const size_t nm = e->sweep ? e->n_sweep : N_METHODS;
    *run = task % e->base.runs;
    *mi = (task / e->base.runs) % nm;
    *si = task / (e->base.runs * nm);
}

static const paper_lqr_method *task_method(const experiment *e, size_t mi)
{
    return e->sweep ? &e->sweep[mi] : &methods[mi];
}

static int run_task(void *ctx, size_t task, unsigned thread)
{
    experiment *e = ctx;
    size_t si, mi, run;
    task_split(e, task, &si, &mi, &run);
    paper_run_result *r = &e->base.results[task];
    if (!e->sweep && !e->method_on[mi]) {
        r->outcome = PAPER_RUN_CAPPED;
        return 0;
    }
    const paper_lqr_method *m = task_method(e, mi);
    const size_t n = e->sizes[si];
    const uint64_t label = e->sweep ? SEED_LABEL_TUNE + mi : mi;
    const uint64_t seed = paper_derive_seed(e->base.seed, label, n, run);
    e->base.seeds[task] = seed;
    if (paper_lqr_run(m, m->batch_per_estimate * n, e->base.lqr[thread], e->theta_star, seed, e->cap, 1,
                      r, NULL))
        return -1;
    pthread_mutex_lock(&e->base.lock);
    e->cell_runs[si * task_methods(e) + mi]++;
    e->cell_episodes[si * task_methods(e) + mi] += (double)(r->iterations * m->batch_per_estimate * n);
    e->done_runs++;
    e->not_converged += r->outcome != PAPER_RUN_CONVERGED;
    e->last_size = n;
    e->last_method = mi;
    e->any_done = 1;
    pthread_mutex_unlock(&e->base.lock);
    return 0;
}

static void monitor(void *ctx, size_t done, int final)
{
    experiment *e = ctx;
    (void)done;
    pthread_mutex_lock(&e->base.lock);
    /* Episodes done, and those left: finished runs' mean per cell, else a prior. */
    double done_ep = 0, left_ep = 0;
    for (size_t si = 0; si < e->n_sizes; ++si)
        for (size_t mi = 0; mi < task_methods(e); ++mi) {
            const size_t c = si * task_methods(e) + mi;
            const double batch = (double)(task_method(e, mi)->batch_per_estimate * e->sizes[si]);
            const double per_run = e->cell_runs[c] ? e->cell_episodes[c] / (double)e->cell_runs[c]
                                   : batch * (e->sweep ? 100.0 : prior_iterations((int)mi, e->sizes[si]));
            done_ep += e->cell_episodes[c];
            if (e->sweep || e->method_on[mi])
                left_ep += per_run * (double)(e->base.runs - e->cell_runs[c]);
        }
    const double frac = done_ep + left_ep > 0 ? done_ep / (done_ep + left_ep) : 0;
    const size_t runs = e->done_runs, bad = e->not_converged;
    char cell[96] = "-";
    if (e->any_done)
        snprintf(cell, sizeof cell, "N=%zu %s", e->last_size, task_method(e, e->last_method)->label);
    pthread_mutex_unlock(&e->base.lock);
    paper_progress_print(&e->base.progress, frac, final, "runs %zu/%zu (%.0f%% of the work), last: %s, "
                         "not converged so far %zu", runs, task_count(e), 100 * frac, cell, bad);
}

static int parse_sizes(const char *text, experiment *e)
{
    e->n_sizes = 0;
    const char *p = text;
    while (*p) {
        char *end;
        unsigned long long v = strtoull(p, &end, 10);
        if (end == p || v < 2 || v > 1000000 || e->n_sizes == N_SIZES_MAX) {
            fprintf(stderr, "--sizes: expected up to %d integers in [2, 1e6] separated by commas, "
                    "got '%s'\n", N_SIZES_MAX, text);
            return -1;
        }
        e->sizes[e->n_sizes++] = (size_t)v;
        p = *end == ',' ? end + 1 : end;
        if (*end && *end != ',') {
            fprintf(stderr, "--sizes: unexpected '%s'\n", end);
            return -1;
        }
    }
    return e->n_sizes ? 0 : -1;
}

static int paper_index(size_t n)
{
    for (size_t i = 0; i < N_PAPER_SIZES; ++i)
        if (paper_sizes[i] == n)
            return (int)i;
    return -1;
}

static void format_count(char *buf, size_t len, double x)
{
    if (x >= 1e6)
        snprintf(buf, len, "%.2fM", x / 1e6);
    else if (x >= 1e3)
        snprintf(buf, len, "%.1fk", x / 1e3);
    else
        snprintf(buf, len, "%.0f", x);
}

/* The iterations of a cell's runs (malloc'd, e->base.runs of them), the cap for
 * runs that did not converge. */
static double *cell_iterations(const experiment *e, size_t si, size_t mi, size_t n_methods)
{
    double *x = calloc(e->base.runs, sizeof *x);
    if (!x) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (size_t r = 0; r < e->base.runs; ++r) {
        const paper_run_result *res = &e->base.results[(si * n_methods + mi) * e->base.runs + r];
        x[r] = res->outcome == PAPER_RUN_CONVERGED ? (double)res->iterations : (double)e->cap;
    }
    return x;
}

/* Mean iterations over the runs of a cell, non-converged runs counted at the cap. */
static paper_stats cell_stats(const experiment *e, size_t si, size_t mi, size_t n_methods,
                              size_t *capped, size_t *diverged, double *modified_share)
{
    double *x = cell_iterations(e, si, mi, n_methods);
    size_t c = 0, d = 0;
    double mod = 0, steps = 0;
    for (size_t r = 0; r < e->base.runs; ++r) {
        const paper_run_result *res = &e->base.results[(si * n_methods + mi) * e->base.runs + r];
        c += res->outcome == PAPER_RUN_CAPPED;
        d += res->outcome == PAPER_RUN_DIVERGED;
        mod += (double)res->modified;
        steps += (double)res->iterations;
    }
    paper_stats s = paper_stats_of(x, e->base.runs);
    free(x);
    *capped = c;
    *diverged = d;
    *modified_share = steps > 0 ? mod / steps : 0;
    return s;
}

/* Median and 90th percentile (nearest rank) of a cell's iterations, the cap for runs
 * that did not converge: the typical run, beside a mean that a few long runs pull up. */
static void cell_quantiles(const experiment *e, size_t si, size_t mi, size_t n_methods,
                           double *median, double *p90, double *max)
{
    double *x = cell_iterations(e, si, mi, n_methods);
    qsort(x, e->base.runs, sizeof *x, paper_cmp_double);
    const size_t n = e->base.runs;
    *median = n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
    size_t k = (size_t)ceil(0.9 * (double)n);
    *p90 = x[(k ? k : 1) - 1];
    *max = x[n - 1];
    free(x);
}

static void format_mean(char *buf, size_t len, paper_stats s, size_t bad)
{
    if (bad)
        snprintf(buf, len, "≥ %.1f ± %.1f (%zu ✗)", s.mean, s.ci95, bad);
    else
        snprintf(buf, len, "%.1f ± %.1f", s.mean, s.ci95);
}

static int tune_pgpe(experiment *e, const paper_cli *cli)
{
    static const double grid[] = {1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3};
    enum { N_GRID = sizeof grid / sizeof grid[0] };
    static char labels[N_GRID][32];
    paper_lqr_method sweep[N_GRID];
    for (size_t i = 0; i < N_GRID; ++i) {
        snprintf(labels[i], sizeof labels[i], "PGPE α=%g", grid[i]);
        sweep[i] = methods[M_PGPE];
        sweep[i].label = labels[i];
        sweep[i].alpha = grid[i];
    }
    e->sweep = sweep;
    e->n_sweep = N_GRID;
    e->sizes[0] = 1000;
    e->n_sizes = 1;
    e->base.runs = 20;
    e->cap = 1000;
    if (paper_lqr_experiment_run(&e->base, task_count(e), cli->threads, run_task, monitor, e, NULL, 0))
        return 1;

    paper_table t;
    paper_table_init(&t, 4);
    paper_table_cell(&t, 0, 0, "α");
    paper_table_cell(&t, 0, 1, "iterations (mean ± 95%% CI)");
    paper_table_cell(&t, 0, 2, "not converged");
    paper_table_cell(&t, 0, 3, "%s", "");
    size_t best = 0;
    double best_mean = INFINITY;
    for (size_t i = 0; i < N_GRID; ++i) {
        size_t capped, diverged;
        double mod;
        paper_stats s = cell_stats(e, 0, i, N_GRID, &capped, &diverged, &mod);
        char buf[96];
        format_mean(buf, sizeof buf, s, capped + diverged);
        paper_table_cell(&t, i + 1, 0, "%g", grid[i]);
        paper_table_cell(&t, i + 1, 1, "%s", buf);
        paper_table_cell(&t, i + 1, 2, "%zu capped, %zu diverged", capped, diverged);
        if (s.mean < best_mean) {
            best_mean = s.mean;
            best = i;
        }
    }
    paper_table_cell(&t, best + 1, 3, "best");
    paper_text out = {0};
    paper_text_printf(&out, "PGPE step-size sweep on the default domain, N = 1000 returns per "
                      "step, 20 runs per α, cap 1000 (non-converged runs count as the cap), "
                      "master seed %llu.\n\n", (unsigned long long)cli->seed);
    paper_table_render(&t, &out);
    paper_text_printf(&out, "\nBest α = %g (the programs use PAPER_PGPE_ALPHA_TUNED = %g).\n",
                      grid[best], PAPER_PGPE_ALPHA_TUNED);
    paper_emit(cli->out, "pgpe_sweep.md", out.data);
    paper_text_free(&out);
    paper_table_free(&t);
    return 0;
}

int main(int argc, char **argv)
{
    const char *runs_text = NULL, *cap_text = NULL, *sizes_text = NULL;
    int tune = 0;
    const paper_option extra[] = {
        {"--runs", &runs_text, NULL},
        {"--cap", &cap_text, NULL},
        {"--sizes", &sizes_text, NULL},
        {"--tune-pgpe", NULL, &tune},
    };
    paper_cli cli;
    int rc = paper_parse_cli(argc, argv, usage, "out/table1", extra, 4, &cli);
    if (rc)
        return rc > 0 ? 0 : 2;

    experiment e;
    memset(&e, 0, sizeof e);
    paper_lqr_experiment_init(&e.base, &cli);
    e.cap = 1000;
    e.n_sizes = N_PAPER_SIZES;
    memcpy(e.sizes, paper_sizes, sizeof paper_sizes);
    for (int m = 0; m < N_METHODS; ++m)
        e.method_on[m] = 1;
    if (runs_text && paper_parse_size("--runs", runs_text, 2, 100000, &e.base.runs))
        return 2;
    if (cap_text && paper_parse_size("--cap", cap_text, 1, 1000000, &e.cap))
        return 2;
    if (sizes_text && parse_sizes(sizes_text, &e))
        return 2;
    if (paper_mkdir_p(cli.out))
        return 1;

    if (paper_lqr_optimum(&paper_lqr_default_domain, &e.theta_star))
        return 1;
    if (paper_lqr_experiment_models(&e.base, &paper_lqr_default_domain, 1, cli.threads))
        return 1;
    paper_progress_init(&e.base.progress, "npgpe-table1");
    fprintf(stderr, "[npgpe-table1] setting %s, master seed %llu, %u threads, theta* = %.6f\n",
            paper_setting_name(cli.setting), (unsigned long long)cli.seed, cli.threads, e.theta_star);

    if (tune) {
        rc = tune_pgpe(&e, &cli);
        paper_lqr_experiment_free(&e.base, 1, cli.threads);
        return rc;
    }

    const size_t n_tasks = task_count(&e);
    char times[96];
    if (paper_lqr_experiment_run(&e.base, n_tasks, cli.threads, run_task, monitor, &e, times,
                                 sizeof times))
        return 1;

    /* Per-run CSV. */
    FILE *f = paper_open_out(cli.out, "table1_runs.csv");
    if (!f)
        return 1;
    fprintf(f, "N,method,run,seed,returns_per_step,outcome,iterations,episodes,final_mean,"
            "modified_newton_steps\n");
    static const char *outcome_name[] = {"converged", "capped", "diverged"};
    for (size_t task = 0; task < n_tasks; ++task) {
        size_t si, mi, run;
        task_split(&e, task, &si, &mi, &run);
        const paper_run_result *r = &e.base.results[task];
        const size_t batch = methods[mi].batch_per_estimate * e.sizes[si];
        fprintf(f, "%zu,%s,%zu,%llu,%zu,%s,%zu,%zu,%.10g,%zu\n", e.sizes[si], methods[mi].key, run,
                (unsigned long long)e.base.seeds[task], batch, outcome_name[r->outcome], r->iterations,
                r->iterations * batch, r->final_mean, r->modified);
    }
    fclose(f);

    /* Per-cell CSV and the Markdown tables. */
    f = paper_open_out(cli.out, "table1.csv");
    if (!f)
        return 1;
    fprintf(f, "N,method,label,returns_per_step,runs,converged,capped,diverged,mean_iterations,"
            "ci95_iterations,mean_episodes,ci95_episodes,modified_share,exact_iterations,"
            "paper_iterations,paper_ci95\n");

    long exact[N_METHODS];
    for (int m = 0; m < N_METHODS; ++m)
        exact[m] = paper_lqr_exact_iterations(&methods[m], e.base.lqr[0], e.theta_star, e.cap);

    paper_table it, ep, med;
    paper_table_init(&it, 1 + N_METHODS + 3);
    paper_table_init(&ep, 1 + N_METHODS);
    paper_table_init(&med, 1 + N_METHODS);
    paper_table_cell(&it, 0, 0, "N per estimate");
    paper_table_cell(&ep, 0, 0, "N per estimate");
    paper_table_cell(&med, 0, 0, "N per estimate");
    const int paper_after[N_METHODS] = {1, 1, 1, 0, 0};
    size_t col = 1;
    for (int m = 0; m < N_METHODS; ++m) {
        paper_table_cell(&it, 0, col++, "%s", methods[m].label);
        if (paper_after[m])
            paper_table_cell(&it, 0, col++, "paper");
        paper_table_cell(&ep, 0, (size_t)m + 1, "%s", methods[m].label);
        paper_table_cell(&med, 0, (size_t)m + 1, "%s", methods[m].label);
    }
    for (size_t si = 0; si < e.n_sizes; ++si) {
        const size_t n = e.sizes[si];
        const int pi = paper_index(n);
        paper_table_cell(&it, si + 1, 0, "%zu", n);
        paper_table_cell(&ep, si + 1, 0, "%zu", n);
        paper_table_cell(&med, si + 1, 0, "%zu", n);
        col = 1;
        for (int m = 0; m < N_METHODS; ++m) {
            size_t capped, diverged;
            double mod;
            paper_stats s = cell_stats(&e, si, (size_t)m, N_METHODS, &capped, &diverged, &mod);
            const size_t batch = methods[m].batch_per_estimate * n;
            char buf[96], a[32], b[32];
            format_mean(buf, sizeof buf, s, capped + diverged);
            paper_table_cell(&it, si + 1, col++, "%s", buf);
            const double (*pc)[2] = paper_column(m);
            if (paper_after[m]) {
                if (pc && pi >= 0)
                    paper_table_cell(&it, si + 1, col, "%g ± %g", pc[pi][0], pc[pi][1]);
                else
                    paper_table_cell(&it, si + 1, col, "–");
                ++col;
            }
            format_count(a, sizeof a, s.mean * (double)batch);
            format_count(b, sizeof b, s.ci95 * (double)batch);
            paper_table_cell(&ep, si + 1, (size_t)m + 1, "%s%s ± %s", capped + diverged ? "≥ " : "", a, b);
            double q50, q90, qmax;
            cell_quantiles(&e, si, (size_t)m, N_METHODS, &q50, &q90, &qmax);
            paper_table_cell(&med, si + 1, (size_t)m + 1, "%g [%g, %g]", q50, q90, qmax);
            fprintf(f, "%zu,%s,\"%s\",%zu,%zu,%zu,%zu,%zu,%.6g,%.6g,%.6g,%.6g,%.4f,%ld,", n,
                    methods[m].key, methods[m].label, batch, e.base.runs, e.base.runs - capped - diverged,
                    capped, diverged, s.mean, s.ci95, s.mean * (double)batch,
                    s.ci95 * (double)batch, mod, exact[m]);
            if (pc && pi >= 0)
                fprintf(f, "%g,%g\n", pc[pi][0], pc[pi][1]);
            else
                fprintf(f, ",\n");
        }
    }
    /* The N -> infinity limit: the same update with exact derivatives. */
    const size_t last = e.n_sizes + 1;
    paper_table_cell(&it, last, 0, "∞ (exact derivatives)");
    col = 1;
    for (int m = 0; m < N_METHODS; ++m) {
        if (exact[m] > 0)
            paper_table_cell(&it, last, col++, "%ld", exact[m]);
        else
            paper_table_cell(&it, last, col++, "no convergence");
        if (paper_after[m])
            paper_table_cell(&it, last, col++, "%s", "");
    }
    fclose(f);

    paper_text out = {0};
    paper_text_printf(&out, "### Table I — iterations to convergence on the scalar LQR (%s setting)\n\n",
                      paper_setting_name(cli.setting));
    paper_table_render(&it, &out);
    paper_text_printf(&out,
        "\nMean iterations ± 95%% CI (Student t) over %zu runs per cell, to the first step with "
        "|μ − θ*| < 0.01, θ* = %.6f. Scalar LQR A = B = Q = R = 1, x0 = 10, one 30-step episode "
        "per policy, γ = 0.95 (the paper prints γ = 0.99, but its ρ* = −0.6037 is the γ = 0.95 "
        "optimum), σ = 0.01, μ0 = −0.1. N is the number of returns per estimate: Newton "
        "columns use 2N returns per step (double sampling), natural PGPE and PGPE use N. "
        "N-PGPE(b_H*): optimal gradient and Hessian baselines; N-PGPE(0): optimal gradient "
        "baseline, no Hessian baseline; antithetic: mirrored pairs μ ± σz, N/2 pairs per "
        "estimate; natural PGPE μ += 3 Σ ∇̂J; PGPE μ += α ∇̂J with α = %s (tuned once with "
        "--tune-pgpe); all gradients with the optimal baseline. Cap %zu iterations: "
        "\"≥ … (k ✗)\" means k runs did not converge within it (capped or diverged) and "
        "count as the cap. The last row is the same update rule with exact derivatives of "
        "J (N → ∞). Master seed %llu, %u threads, %s.\n\n",
        e.base.runs, e.theta_star, PAPER_PGPE_ALPHA_TUNED_TEXT, e.cap, (unsigned long long)cli.seed, cli.threads, times);
    paper_text_printf(&out, "### Episodes to convergence (mean iterations × returns per step)\n\n");
    paper_table_render(&ep, &out);
    paper_text_printf(&out, "\nSame runs. Episodes = policies evaluated, one 30-step episode "
                      "each: the fair cost across methods that use N or 2N returns per step.\n\n");
    paper_text_printf(&out, "### Median iterations [90th percentile, maximum]\n\n");
    paper_table_render(&med, &out);
    paper_text_printf(&out, "\nSame runs; a run that did not converge counts as the cap (%zu). "
                      "The typical run beside the mean, which a few long runs can pull up.\n\n",
                      e.cap);
    paper_emit(cli.out, "table1.md", out.data);
    paper_text_free(&out);
    paper_table_free(&it);
    paper_table_free(&ep);
    paper_table_free(&med);

    if (paper_plot(&cli, "table1.py") == 0)
        fprintf(stderr, "[npgpe-table1] wrote %s/table1.png\n", cli.out);
    paper_lqr_experiment_free(&e.base, 1, cli.threads);
    return 0;
}
