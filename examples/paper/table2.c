/*
 * npgpe-table2: Table II of the paper, the six PD gains of the quadrotor's
 * cascaded controller optimized by PGPE, natural PGPE and both N-PGPE
 * variants under the d1 and d2 rewards, with the library's quadrotor model.
 * The batch of each step is flown in parallel threads, one model handle per
 * thread. See --help.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "paper_common.h"

#define DIM 6
static const double rho0[DIM] = {1, -1, 80, 0.8, 0.8, 1.6};
#define SIGMA 0.01
#define SEED_LABEL 300

enum { D_L1, D_L2, N_DIST };
static const npgpe_distance distance_id[N_DIST] = {NPGPE_DISTANCE_L1, NPGPE_DISTANCE_L2_SQUARED};
static const char *distance_key[N_DIST] = {"d1", "d2"};
static const char *distance_text[N_DIST] = {"d₁ = ‖·‖₁", "d₂ = ‖·‖₂²"};
/* The paper's Table II: return of rho0, then PGPE, N-PGPE(b_H*), N-PGPE(0), natural. */
static const double paper_rho0[N_DIST] = {-225.6, -14.45};

enum { M_PGPE, M_BH, M_B0, M_NAT, M_BH_TR, M_BH_LS, M_BH_ANTI, M_BH_REG, N_METHODS };
typedef struct {
    const char *label, *key;
    npgpe_method method;
    int hessian_baseline_none;
    npgpe_step_control step_control;
    int antithetic;
    npgpe_estimator estimator;
    double alpha[N_DIST];       /* PGPE and natural: the step size per distance, tuned here */
    double paper_alpha[N_DIST]; /* the paper's */
    double paper[N_DIST];
} method_spec;
/* PGPE and natural alpha: the best of the grid of --alpha-grid (quick setting)
 * on the default task (docs/table2.md, "Step sizes"); d1's at the grid's edge. */
static const method_spec methods[N_METHODS] = {
    {"PGPE", "pgpe", NPGPE_PGPE, 0, NPGPE_STEP_UNIT, 0, NPGPE_ESTIMATOR_SCORE, {0.1, 1},
     {1e-4, 1e-2}, {-187, -13.58}},
    {"N-PGPE(b_H*)", "npgpe_bh", NPGPE_NEWTON, 0, NPGPE_STEP_UNIT, 0, NPGPE_ESTIMATOR_SCORE, {0, 0},
     {0, 0}, {-152, -11.7}},
    {"N-PGPE(0)", "npgpe_0", NPGPE_NEWTON, 1, NPGPE_STEP_UNIT, 0, NPGPE_ESTIMATOR_SCORE, {0, 0},
     {0, 0}, {-204.9, -12.9}},
    {"natural PGPE", "natural", NPGPE_NATURAL, 0, NPGPE_STEP_UNIT, 0, NPGPE_ESTIMATOR_SCORE,
     {1000, 5000}, {1, 5}, {-192, -11.5}},
    /* Beyond the paper: the library's step controls, sampling and estimator options. */
    {"N-PGPE(b_H*) trust region", "npgpe_bh_tr", NPGPE_NEWTON, 0, NPGPE_STEP_TRUST_REGION, 0,
     NPGPE_ESTIMATOR_SCORE, {0, 0}, {0, 0}, {NAN, NAN}},
    {"N-PGPE(b_H*) line search", "npgpe_bh_ls", NPGPE_NEWTON, 0, NPGPE_STEP_LINE_SEARCH, 0,
     NPGPE_ESTIMATOR_SCORE, {0, 0}, {0, 0}, {NAN, NAN}},
    {"N-PGPE(b_H*) antithetic", "npgpe_bh_anti", NPGPE_NEWTON, 0, NPGPE_STEP_UNIT, 1,
     NPGPE_ESTIMATOR_SCORE, {0, 0}, {0, 0}, {NAN, NAN}},
    {"N-PGPE regression", "npgpe_reg", NPGPE_NEWTON, 0, NPGPE_STEP_UNIT, 0,
     NPGPE_ESTIMATOR_REGRESSION, {0, 0}, {0, 0}, {NAN, NAN}},
};
/* The step-size grid of --alpha-grid: the paper's alpha times these
 * (--alpha-factors F,... runs a subset or other factors). */
#define MAX_GRID 16
static double alpha_grid[MAX_GRID] = {0.1, 0.3, 1, 3, 10, 30, 100, 300, 1000};
static size_t n_grid = 9;

static const char usage[] =
    "npgpe-table2 — Table II of the paper: PD gains of the quadrotor.\n"
    "\n"
    "The library's 6-DoF quadrotor (Eq. (3), OS4 parameters, rk8pd, 0.01 s zero-order\n"
    "hold) flies a 40 s reference under the cascaded PD controller with gains\n"
    "rho = [k_x, k_y, k_z, k_phi, k_theta, k_psi]; the return is -sum_k d(xi_k, xi_ref_k)\n"
    "over the flight (gamma = 1), d1 = |.|_1 or d2 = |.|_2^2 on the position.\n"
    "Search distribution N(rho, 0.01^2 I) from rho0 = [1, -1, 80, 0.8, 0.8, 1.6].\n"
    "Reference (--reference): waypoints (default; the task calibrated to the paper's\n"
    "R(rho0), docs/table2.md) or figure-eight (the earlier default).\n"
    "Methods (--methods KEY,...; all by default), optimal gradient baseline everywhere:\n"
    "  pgpe           PGPE, mu += alpha grad\n"
    "  natural        natural PGPE, mu += alpha Sigma grad\n"
    "  npgpe_bh       N-PGPE(b_H*): no step size, optimal Hessian baseline, double sampling\n"
    "  npgpe_0        N-PGPE(0): no Hessian baseline\n"
    "  beyond the paper, N-PGPE(b_H*) with the library's options:\n"
    "  npgpe_bh_tr    NPGPE_STEP_TRUST_REGION (2 extra flights per iteration)\n"
    "  npgpe_bh_ls    NPGPE_STEP_LINE_SEARCH (candidate means flown per iteration)\n"
    "  npgpe_bh_anti  antithetic (mirrored) sampling\n"
    "  npgpe_reg      NPGPE_ESTIMATOR_REGRESSION (quadratic least-squares fit)\n"
    "Step sizes: PGPE 0.1 (d1), 1 (d2); natural 1000 (d1), 5000 (d2): re-tuned on the\n"
    "default task by --alpha-grid (see docs/table2.md); --paper-alpha uses the paper's\n"
    "(PGPE 1e-4, 1e-2; natural 1, 5).\n"
    "The same number of flights per step (the batch) for every method; Newton uses half\n"
    "for the gradient and half for the Hessian.\n"
    "\n"
    "Settings (flights per step, iterations, seeds per method):\n"
    "  --quick   200 flights, 10 iterations, 1 seed\n"
    "  --medium  1000 flights, 30 iterations, 3 seeds\n"
    "  --full    4000 flights, 100 iterations (the paper's), 5 seeds\n"
    "Program flags: --batch B, --iterations I, --repeats K (seeds per method) override\n"
    "the setting; --methods KEY,... runs only those; --reference NAME;\n"
    "--paper-alpha; --alpha-grid runs PGPE and natural PGPE with the paper's alpha times\n"
    "0.1, 0.3, 1, ..., 1000 instead (table2_alpha_grid.md and .csv; --alpha-factors\n"
    "F,F,... other factors, at most 16); --cost flies one\n"
    "batch, prints the flights per second and projects the setting's time, and stops;\n"
    "--calibration prints what the default task's calibration rests on\n"
    "(table2_calibration.md: R(rho0), gradient, one-step gain, gain profiles).\n"
    "The reported return is that of the mean rho after the last step (one flight; the\n"
    "flight is deterministic). With K > 1 the table adds the mean, 95 % Student-t\n"
    "interval and range over the K seeds. Seeds: repeat r of method m on distance k has\n"
    "seed splitmix(seed, 300 + m, k, r), m = 0..3 in the order above; the options beyond\n"
    "the paper use the seeds of N-PGPE(b_H*) (m = 1): a paired comparison.\n"
    "Output (in --out, default out/table2): table2.md, table2.csv (learning curves: the\n"
    "return of the mean and the mean gains per iteration), table2_flight_d1.csv and\n"
    "table2_flight_d2.csv (rho0 and the best final gains flown: time, state, reference,\n"
    "reward per step), table2.png (learning curves, mean and 95 % band over the seeds),\n"
    "table2_flight.png (3-D flight and per-step reward, as the paper's Figure 4).\n"
    "\n";

typedef struct {
    size_t batch, iterations;
    unsigned threads;
    npgpe_quadrotor **quad; /* [thread][distance] */
    int dist;
    double *theta; /* batch x DIM, then the mean as row `batch` */
    double *ret;   /* batch + 1 */
    int error;
    npgpe_quadrotor_reference reference;
    const char *reference_name;
} batch_ctx;

static int fly_task(void *ctx, size_t task, unsigned thread)
{
    batch_ctx *b = ctx;
    npgpe_quadrotor *q = b->quad[thread * N_DIST + (unsigned)b->dist];
    npgpe_status s = npgpe_quadrotor_return(q, &b->theta[task * DIM], &b->ret[task]);
    if (s != NPGPE_OK) {
        fprintf(stderr, "npgpe_quadrotor_return: %s: %s\n", npgpe_status_string(s),
                npgpe_quadrotor_last_error(q));
        return -1;
    }
    return 0;
}

typedef struct {
    double *curve;  /* iterations + 1: return of the mean before each step, and the final */
    double *means;  /* (iterations + 1) x DIM */
    size_t steps;   /* steps taken */
    size_t modified;  /* Newton steps whose Hessian estimate had to be modified */
    size_t shortened; /* steps the trust region cut below the Newton step */
    size_t rejected;  /* steps the trust region rejected (the mean stayed) */
    size_t flights;   /* flights the optimizer asked for, candidate evaluations included */
    int stopped;    /* the library refused a step: the mean would leave the finite range */
    uint64_t seed;
} config_result;

static double flight_return(batch_ctx *b, const double *gains)
{
    memcpy(&b->theta[b->batch * DIM], gains, DIM * sizeof *gains);
    if (fly_task(b, b->batch, 0))
        return NAN;
    return b->ret[b->batch];
}

static int run_config(batch_ctx *b, int m, int d, double alpha, uint64_t seed, config_result *res,
                      paper_progress *prog, double work_before, double work_total)
{
    const method_spec *ms = &methods[m];
    double sigma[DIM];
    for (int i = 0; i < DIM; ++i)
        sigma[i] = SIGMA;
    npgpe *h = NULL;
    npgpe_status s = npgpe_create(&h, ms->method, DIM, rho0, sigma, b->batch, seed);
    if (s != NPGPE_OK) {
        fprintf(stderr, "npgpe_create: %s\n", npgpe_status_string(s));
        return -1;
    }
    if (ms->method != NPGPE_NEWTON)
        s = npgpe_set_step_size(h, alpha);
    if (s == NPGPE_OK && ms->antithetic)
        s = npgpe_set_antithetic(h, 1);
    if (s == NPGPE_OK && ms->estimator != NPGPE_ESTIMATOR_SCORE)
        s = npgpe_set_estimator(h, ms->estimator);
    if (s == NPGPE_OK && ms->hessian_baseline_none)
        s = npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE);
    if (s == NPGPE_OK && ms->step_control != NPGPE_STEP_UNIT)
        s = npgpe_set_step_control(h, ms->step_control);
    /* The whole batch is asked before any return is told. */
    if (s == NPGPE_OK)
        s = npgpe_set_max_pending(h, b->batch);
    if (paper_fail(s, ms->label, npgpe_last_error(h))) {
        npgpe_destroy(h);
        return -1;
    }
    b->dist = d;
    res->seed = seed;
    res->steps = 0;
    res->modified = res->shortened = res->rejected = res->flights = 0;
    res->stopped = 0;
    double best = -INFINITY;
    uint64_t *ids = malloc(b->batch * sizeof *ids);
    int rc = -1;
    for (size_t it = 0; it < b->iterations; ++it) {
        npgpe_get_mean(h, &res->means[it * DIM]);
        /* One iteration: the batch, then under step control the phases that
         * evaluate candidate means, until the library completes the iteration. */
        for (int phase = 0; npgpe_iteration(h) == it; ++phase) {
            const size_t n = npgpe_asks_left(h);
            if (n > b->batch) {
                fprintf(stderr, "npgpe_asks_left: %zu asks exceed the batch buffer\n", n);
                goto done;
            }
            if (n && paper_fail(npgpe_sample_batch(h, n, b->theta, ids), "npgpe_sample_batch",
                                npgpe_last_error(h)))
                goto done;
            /* The asks and, in the first phase, the current mean (row n) fly in parallel. */
            size_t tasks = n;
            if (phase == 0) {
                memcpy(&b->theta[n * DIM], &res->means[it * DIM], DIM * sizeof(double));
                ++tasks;
            }
            if (paper_parallel_for(tasks, 4, b->threads, fly_task, b, NULL, NULL))
                goto done;
            if (phase == 0)
                res->curve[it] = b->ret[n];
            res->flights += n;
            if (n && paper_fail(npgpe_report_batch(h, n, ids, b->ret), "npgpe_report_batch",
                                npgpe_last_error(h)))
                goto done;
            s = npgpe_step(h);
            if (s == NPGPE_ENUMERIC) {
                fprintf(stderr, "\n[npgpe-table2] %s %s: step %zu refused (%s); the run stops "
                        "there\n", distance_key[d], ms->label, it + 1, npgpe_last_error(h));
                res->stopped = 1;
                goto finish;
            }
            if (paper_fail(s, "npgpe_step", npgpe_last_error(h)))
                goto done;
        }
        if (res->curve[it] > best)
            best = res->curve[it];
        res->steps = it + 1;
        unsigned flags = 0;
        npgpe_get_step_flags(h, &flags);
        res->modified += (flags & NPGPE_FLAG_HESSIAN_MODIFIED) != 0;
        res->shortened += (flags & NPGPE_FLAG_STEP_SHORTENED) != 0;
        res->rejected += (flags & NPGPE_FLAG_STEP_REJECTED) != 0;
        const double done = work_before + (double)(it + 1);
        paper_progress_print(prog, done / work_total, it + 1 == b->iterations,
                             "%s %-12s it %zu/%zu, return of mean %.4g, best %.4g",
                             distance_key[d], ms->label, it + 1, b->iterations, res->curve[it], best);
    }
finish:
    npgpe_get_mean(h, &res->means[res->steps * DIM]);
    res->curve[res->steps] = flight_return(b, &res->means[res->steps * DIM]);
    rc = isfinite(res->curve[res->steps]) ? 0 : -1;
done:
    free(ids);
    npgpe_destroy(h);
    return rc;
}

static double step_reward(int d, const double *row)
{
    const double ex = row[1] - row[13], ey = row[2] - row[14], ez = row[3] - row[15];
    return d == D_L1 ? -(fabs(ex) + fabs(ey) + fabs(ez)) : -(ex * ex + ey * ey + ez * ez);
}

/* Flies rho0 and `best` with distance d and writes both trajectories. */
static int write_flights(const paper_cli *cli, npgpe_quadrotor *q, int d, const double *best,
                         const char *best_label)
{
    size_t rows = 0;
    if (npgpe_quadrotor_set_distance(q, distance_id[d]) != NPGPE_OK ||
        npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL) != NPGPE_OK)
        return -1;
    double *buf = malloc(rows * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS * sizeof *buf);
    char name[64];
    snprintf(name, sizeof name, "table2_flight_%s.csv", distance_key[d]);
    FILE *f = paper_open_out(cli->out, name);
    if (!buf || !f) {
        free(buf);
        if (f)
            fclose(f);
        return -1;
    }
    fprintf(f, "gains,label,t,x,y,z,xdot,ydot,zdot,phi,theta,psi,p,q,r,x_ref,y_ref,z_ref,reward\n");
    const double *gains[2] = {rho0, best};
    const char *labels[2] = {"rho0", best_label};
    for (int g = 0; g < 2; ++g) {
        size_t n = 0;
        double ret = 0;
        npgpe_status s = npgpe_quadrotor_trajectory(q, gains[g], buf, rows, &n, &ret);
        if (s != NPGPE_OK) {
            fprintf(stderr, "npgpe_quadrotor_trajectory: %s: %s\n", npgpe_status_string(s),
                    npgpe_quadrotor_last_error(q));
            break;
        }
        for (size_t j = 0; j < n; ++j) {
            const double *row = &buf[j * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS];
            fprintf(f, "%s,\"%s\"", g == 0 ? "rho0" : "best", labels[g]);
            for (int c = 0; c < NPGPE_QUADROTOR_TRAJECTORY_COLUMNS; ++c)
                fprintf(f, ",%.8g", row[c]);
            /* Row j >= 1 closes control step j - 1, whose reward it carries. */
            if (j == 0)
                fprintf(f, ",\n");
            else
                fprintf(f, ",%.8g\n", step_reward(d, row));
        }
    }
    free(buf);
    return fclose(f) == 0 ? 0 : -1;
}

static double final_return(const config_result *r) { return r->curve[r->steps]; }

/* --methods KEY,KEY,...: the methods to run (all when text is NULL). */
static int parse_methods(const char *text, int *on)
{
    for (int m = 0; m < N_METHODS; ++m)
        on[m] = text == NULL;
    if (!text)
        return 0;
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, ',');
        const size_t len = end ? (size_t)(end - p) : strlen(p);
        int found = 0;
        for (int m = 0; m < N_METHODS; ++m)
            if (strlen(methods[m].key) == len && !strncmp(methods[m].key, p, len))
                on[m] = found = 1;
        if (!found) {
            fprintf(stderr, "--methods: unknown method '%.*s'; the keys are", (int)len, p);
            for (int m = 0; m < N_METHODS; ++m)
                fprintf(stderr, " %s", methods[m].key);
            fprintf(stderr, "\n");
            return -1;
        }
        p = end ? end + 1 : p + len;
    }
    return 0;
}

static int method_on[N_METHODS];
static int use_paper_alpha;

static double alpha_of(int m, int d)
{
    return use_paper_alpha ? methods[m].paper_alpha[d] : methods[m].alpha[d];
}

/* Repeat k of method m on distance d: the N-PGPE(b_H*) variants draw the
 * seeds of N-PGPE(b_H*), a paired comparison. */
static uint64_t run_seed(uint64_t master, int m, int d, size_t k)
{
    const int label = m >= M_BH_TR ? M_BH : m;
    return paper_derive_seed(master, SEED_LABEL + (uint64_t)label, (uint64_t)d, k);
}

/* Flights of one run of method m: the batch and the mean per iteration, and
 * the candidate means a step control flies (at most 2 for the trust region,
 * a few for the line search; counted as 2). */
static double flights_per_run(int m, const batch_ctx *b)
{
    const double extra = methods[m].step_control != NPGPE_STEP_UNIT ? 2.0 : 0.0;
    return (double)b->iterations * ((double)b->batch + 1.0 + extra) + 1.0;
}

/* --cost: flies samples around rho0 (one batch, at most 400) on all threads
 * and projects the setting's cost from the flights per second measured. */
static int measure_cost(batch_ctx *b, const paper_cli *cli, size_t repeats)
{
    double sigma[DIM];
    for (int i = 0; i < DIM; ++i)
        sigma[i] = SIGMA;
    npgpe *h = NULL;
    uint64_t *ids = malloc(b->batch * sizeof *ids);
    if (!ids || npgpe_create(&h, NPGPE_PGPE, DIM, rho0, sigma, b->batch, cli->seed) != NPGPE_OK ||
        npgpe_set_max_pending(h, b->batch) != NPGPE_OK ||
        npgpe_sample_batch(h, b->batch, b->theta, ids) != NPGPE_OK) {
        free(ids);
        npgpe_destroy(h);
        return 1;
    }
    b->dist = D_L1;
    const double t0 = paper_now(), cpu0 = paper_cpu_seconds();
    const size_t n = b->batch < 400 ? b->batch : 400;
    const int rc = paper_parallel_for(n, 4, b->threads, fly_task, b, NULL, NULL);
    const double wall = paper_now() - t0, cpu = paper_cpu_seconds() - cpu0;
    free(ids);
    npgpe_destroy(h);
    if (rc)
        return 1;
    double flights = 0.0;
    for (int m = 0; m < N_METHODS; ++m)
        if (method_on[m])
            flights += N_DIST * (double)repeats * flights_per_run(m, b);
    const double per_wall = (double)n / wall, per_cpu = (double)n / cpu;
    char tw[32], tc[32];
    paper_format_duration(flights / per_wall, tw, sizeof tw);
    paper_format_duration(flights / per_cpu, tc, sizeof tc);
    printf("%zu flights of 40 s on %u threads: %.3g s wall, %.3g s CPU: %.1f flights/s wall, "
           "%.1f flights per CPU-second (%.2f ms CPU per flight).\n"
           "Setting %s (%zu flights x %zu iterations, %zu seed(s), the methods selected): about "
           "%.3g flights, %s wall on %u threads at this rate, %s CPU.\n",
           n, b->threads, wall, cpu, per_wall, per_cpu, 1e3 / per_cpu,
           paper_setting_name(cli->setting), b->batch, b->iterations, repeats, flights, tw,
           b->threads, tc);
    return 0;
}

/* "mean ± ci [min, max]" of the final returns of n runs (sorted on return). */
static void spread_cell(paper_table *t, size_t row, size_t col, double *finals, size_t n, double J0)
{
    const paper_stats st = paper_stats_of(finals, n);
    qsort(finals, n, sizeof *finals, paper_cmp_double);
    if (n > 1)
        paper_table_cell(t, row, col, "%.4g ± %.2g (%+.1f%%) [%.4g, %.4g]", st.mean, st.ci95,
                         100.0 * (st.mean - J0) / fabs(J0), finals[0], finals[n - 1]);
    else
        paper_table_cell(t, row, col, "%.4g (%+.1f%%)", st.mean, 100.0 * (st.mean - J0) / fabs(J0));
}

/* --alpha-grid: PGPE and natural PGPE with the paper's alpha times each factor
 * of alpha_grid, the setting's batch, iterations and seeds. */
static int run_alpha_grid(batch_ctx *b, const paper_cli *cli, size_t repeats, const double *J0)
{
    const int grid_methods[2] = {M_PGPE, M_NAT};
    config_result r;
    r.curve = malloc((b->iterations + 1) * sizeof(double));
    r.means = malloc((b->iterations + 1) * DIM * sizeof(double));
    double *finals = malloc(repeats * sizeof *finals);
    FILE *f = paper_open_out(cli->out, "table2_alpha_grid.csv");
    if (!r.curve || !r.means || !finals || !f)
        return 1;
    fprintf(f, "distance,method,alpha,repeat,seed,final_return,stopped\n");
    paper_table t;
    paper_table_init(&t, 6);
    char head[64];
    snprintf(head, sizeof head, "R(final), %zu seed(s)%s", repeats,
             repeats > 1 ? ": mean ± 95% CI [min, max]" : "");
    const char *heads[6] = {"distance", "method", "α", "× paper's α", head, "best"};
    for (size_t c = 0; c < 6; ++c)
        paper_table_cell(&t, 0, c, "%s", heads[c]);
    paper_progress prog;
    paper_progress_init(&prog, "npgpe-table2");
    const double total = 2.0 * N_DIST * n_grid * (double)repeats * (double)b->iterations;
    double done = 0.0;
    size_t row = 1;
    const double t0 = paper_now(), cpu0 = paper_cpu_seconds();
    for (int d = 0; d < N_DIST; ++d)
        for (int gm = 0; gm < 2; ++gm) {
            const int m = grid_methods[gm];
            double best = -INFINITY;
            size_t best_row = 0;
            for (size_t g = 0; g < n_grid; ++g) {
                const double alpha = methods[m].paper_alpha[d] * alpha_grid[g];
                for (size_t k = 0; k < repeats; ++k) {
                    const uint64_t seed = run_seed(cli->seed, m, d, k);
                    if (run_config(b, m, d, alpha, seed, &r, &prog, done, total))
                        return 1;
                    done += (double)b->iterations;
                    finals[k] = final_return(&r);
                    fprintf(f, "%s,%s,%g,%zu,%llu,%.10g,%d\n", distance_key[d], methods[m].key,
                            alpha, k, (unsigned long long)seed, finals[k], r.stopped);
                }
                const double mean = paper_stats_of(finals, repeats).mean;
                paper_table_cell(&t, row, 0, "%s", distance_text[d]);
                paper_table_cell(&t, row, 1, "%s", methods[m].label);
                paper_table_cell(&t, row, 2, "%g", alpha);
                paper_table_cell(&t, row, 3, "%g", alpha_grid[g]);
                spread_cell(&t, row, 4, finals, repeats, J0[d]);
                paper_table_cell(&t, row, 5, " ");
                if (mean > best) {
                    best = mean;
                    best_row = row;
                }
                ++row;
            }
            paper_table_cell(&t, best_row, 5, "best");
        }
    char times[96];
    paper_progress_finish(&prog, t0, cpu0, times, sizeof times);
    fclose(f);
    paper_text out = {0};
    paper_text_printf(&out, "### Table II step sizes — grid (%s setting, %s reference)\n\n",
                      paper_setting_name(cli->setting), b->reference_name);
    paper_table_render(&t, &out);
    paper_text_printf(&out,
        "\nR(final) = return of the mean after %zu iterations of %zu flights each, from ρ0 "
        "(R(ρ0) = %.4g on d₁, %.4g on d₂); improvement against R(ρ0) in brackets. The same "
        "seeds for every α of a method (paired). best = the highest mean R(final) of the "
        "method on that distance. Master seed %llu, %u threads, %s.\n\n",
        b->iterations, b->batch, J0[D_L1], J0[D_L2], (unsigned long long)cli->seed,
        cli->threads, times);
    paper_emit(cli->out, "table2_alpha_grid.md", out.data);
    paper_text_free(&out);
    paper_table_free(&t);
    free(finals);
    free(r.curve);
    free(r.means);
    return 0;
}

/* --calibration: what the calibration of the default task rests on, for each
 * built-in reference: R(rho0) against the paper's, the ratio N R_d2 / R_d1^2
 * (N steps; about 1 when the error is steady on one axis), the gradient by
 * central differences (h = sigma) and the first-order gain of one step of the
 * paper's PGPE, alpha |grad|^2 / |R|, against the paper's whole PGPE run, and
 * the returns along the position and attitude gains scaled together. */
static int run_calibration(batch_ctx *b, const paper_cli *cli)
{
    static const struct { npgpe_quadrotor_reference id; const char *name; } refs[2] = {
        {NPGPE_QUADROTOR_REFERENCE_WAYPOINTS, "waypoints"},
        {NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT, "figure-eight"}};
    static const double scales[] = {0.6, 0.8, 1.0, 1.25, 1.5, 2.0};
    paper_text out = {0};
    paper_text_printf(&out, "### Calibration of the default task (ρ0 = [1, −1, 80, 0.8, 0.8, 1.6])\n\n");
    paper_table t, prof;
    paper_table_init(&t, 7);
    paper_table_init(&prof, 2 + (sizeof scales / sizeof *scales));
    const char *head[7] = {"reference", "distance", "R(ρ0) (paper)", "N·R_d2/R_d1²",
                           "∂R/∂ρ at ρ0 (central differences, h = 0.01)",
                           "one paper PGPE step, first order", "paper's whole PGPE run"};
    for (size_t c = 0; c < 7; ++c)
        paper_table_cell(&t, 0, c, "%s", head[c]);
    paper_table_cell(&prof, 0, 0, "reference, distance");
    paper_table_cell(&prof, 0, 1, "gains scaled");
    for (size_t j = 0; j < sizeof scales / sizeof *scales; ++j)
        paper_table_cell(&prof, 0, 2 + j, "× %g", scales[j]);
    size_t row = 1, prow = 1, steps = 0;
    for (int r = 0; r < 2; ++r) {
        for (size_t i = 0; i < (size_t)cli->threads * N_DIST; ++i)
            if (npgpe_quadrotor_use_reference(b->quad[i], refs[r].id) != NPGPE_OK)
                return 1;
        double R[N_DIST];
        for (int d = 0; d < N_DIST; ++d) {
            b->dist = d;
            R[d] = flight_return(b, rho0);
        }
        if (npgpe_quadrotor_trajectory(b->quad[0], rho0, NULL, 0, &steps, NULL) != NPGPE_OK)
            return 1;
        --steps;
        for (int d = 0; d < N_DIST; ++d) {
            b->dist = d;
            /* rows 0..11: rho0 +- h e_i, flown in parallel */
            for (int i = 0; i < 2 * DIM; ++i) {
                memcpy(&b->theta[i * DIM], rho0, sizeof rho0);
                b->theta[i * DIM + i / 2] += i % 2 ? -SIGMA : SIGMA;
            }
            if (paper_parallel_for(2 * DIM, 1, b->threads, fly_task, b, NULL, NULL))
                return 1;
            double g[DIM], g2 = 0.0;
            for (int i = 0; i < DIM; ++i) {
                g[i] = (b->ret[2 * i] - b->ret[2 * i + 1]) / (2.0 * SIGMA);
                g2 += g[i] * g[i];
            }
            const double paper_gain = (methods[M_PGPE].paper[d] - paper_rho0[d]) / fabs(paper_rho0[d]);
            paper_table_cell(&t, row, 0, "%s", refs[r].name);
            paper_table_cell(&t, row, 1, "%s", distance_text[d]);
            paper_table_cell(&t, row, 2, "%.4g (%.4g, %+.1f%%)", R[d], paper_rho0[d],
                             100.0 * (R[d] / paper_rho0[d] - 1.0));
            paper_table_cell(&t, row, 3, "%.3f", (double)steps * fabs(R[D_L2]) / (R[D_L1] * R[D_L1]));
            paper_table_cell(&t, row, 4, "[%.3g, %.3g, %.3g, %.3g, %.3g, %.3g]", g[0], g[1], g[2],
                             g[3], g[4], g[5]);
            paper_table_cell(&t, row, 5, "α = %g: %+.1f%%", methods[M_PGPE].paper_alpha[d],
                             100.0 * methods[M_PGPE].paper_alpha[d] * g2 / fabs(R[d]));
            paper_table_cell(&t, row, 6, "%+.1f%%", 100.0 * paper_gain);
            ++row;
            /* Profiles: (k_x, k_y) and (k_phi, k_theta) scaled together. */
            for (int which = 0; which < 2; ++which) {
                const size_t ns = sizeof scales / sizeof *scales;
                for (size_t j = 0; j < ns; ++j) {
                    memcpy(&b->theta[j * DIM], rho0, sizeof rho0);
                    for (int i = 3 * which; i < 3 * which + 2; ++i)
                        b->theta[j * DIM + i] *= scales[j];
                }
                if (paper_parallel_for(ns, 1, b->threads, fly_task, b, NULL, NULL))
                    return 1;
                paper_table_cell(&prof, prow, 0, "%s, %s", refs[r].name, distance_key[d]);
                paper_table_cell(&prof, prow, 1, which ? "k_φ, k_θ" : "k_x, k_y");
                for (size_t j = 0; j < ns; ++j)
                    paper_table_cell(&prof, prow, 2 + j, "%.4g", b->ret[j]);
                ++prow;
            }
        }
    }
    paper_table_render(&t, &out);
    paper_text_printf(&out, "\nOne paper PGPE step, first order = α |∂R/∂ρ|² / |R(ρ0)|, the gain "
                      "of μ += α ∇R; the paper's whole PGPE run is (R_PGPE − R(ρ0)) / |R(ρ0)| of "
                      "its Table II. N = %zu control steps.\n\nReturns with two gains of ρ0 scaled "
                      "together (the others at ρ0):\n\n", steps);
    paper_table_render(&prof, &out);
    paper_text_printf(&out, "\n");
    paper_emit(cli->out, "table2_calibration.md", out.data);
    paper_text_free(&out);
    paper_table_free(&t);
    paper_table_free(&prof);
    return 0;
}

int main(int argc, char **argv)
{
    const char *batch_text = NULL, *iter_text = NULL, *rep_text = NULL, *methods_text = NULL;
    const char *ref_text = NULL, *factors_text = NULL;
    int grid = 0, cost = 0, calibration = 0;
    const paper_option extra[] = {{"--batch", &batch_text, NULL},
                                  {"--iterations", &iter_text, NULL},
                                  {"--repeats", &rep_text, NULL},
                                  {"--methods", &methods_text, NULL},
                                  {"--reference", &ref_text, NULL},
                                  {"--paper-alpha", NULL, &use_paper_alpha},
                                  {"--alpha-grid", NULL, &grid},
                                  {"--cost", NULL, &cost},
                                  {"--calibration", NULL, &calibration},
                                  {"--alpha-factors", &factors_text, NULL}};
    paper_cli cli;
    int rc = paper_parse_cli(argc, argv, usage, "out/table2", extra, 10, &cli);
    if (rc)
        return rc > 0 ? 0 : 2;
    if (parse_methods(methods_text, method_on))
        return 2;
    batch_ctx b;
    memset(&b, 0, sizeof b);
    b.reference = NPGPE_QUADROTOR_REFERENCE_WAYPOINTS;
    b.reference_name = "waypoints";
    if (ref_text && !strcmp(ref_text, "figure-eight")) {
        b.reference = NPGPE_QUADROTOR_REFERENCE_FIGURE_EIGHT;
        b.reference_name = "figure-eight";
    } else if (ref_text && strcmp(ref_text, "waypoints")) {
        fprintf(stderr, "--reference: expected waypoints or figure-eight, got '%s'\n", ref_text);
        return 2;
    }
    if (factors_text) {
        n_grid = 0;
        for (const char *p = factors_text; *p && n_grid < MAX_GRID;) {
            char *end = NULL;
            const double v = strtod(p, &end);
            if (end == p || !(v > 0.0) || !isfinite(v) || (*end && *end != ',')) {
                fprintf(stderr, "--alpha-factors: expected positive numbers separated by commas, "
                        "got '%s'\n", factors_text);
                return 2;
            }
            alpha_grid[n_grid++] = v;
            p = *end ? end + 1 : end;
        }
    }
    b.threads = cli.threads;
    b.batch = cli.setting == PAPER_FULL ? 4000 : cli.setting == PAPER_MEDIUM ? 1000 : 200;
    b.iterations = cli.setting == PAPER_FULL ? 100 : cli.setting == PAPER_MEDIUM ? 30 : 10;
    size_t repeats = cli.setting == PAPER_FULL ? 5 : cli.setting == PAPER_MEDIUM ? 3 : 1;
    if (batch_text && paper_parse_size("--batch", batch_text, 4, 1000000, &b.batch))
        return 2;
    if (iter_text && paper_parse_size("--iterations", iter_text, 1, 100000, &b.iterations))
        return 2;
    if (rep_text && paper_parse_size("--repeats", rep_text, 1, 1000, &repeats))
        return 2;
    if (paper_mkdir_p(cli.out))
        return 1;
    b.quad = calloc((size_t)cli.threads * N_DIST, sizeof *b.quad);
    b.theta = malloc((b.batch + 1) * DIM * sizeof *b.theta);
    b.ret = malloc((b.batch + 1) * sizeof *b.ret);
    const size_t n_res = (size_t)N_DIST * N_METHODS * repeats;
    config_result *res = calloc(n_res, sizeof *res);
    if (!b.quad || !b.theta || !b.ret || !res) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    for (unsigned t = 0; t < cli.threads; ++t)
        for (int d = 0; d < N_DIST; ++d) {
            npgpe_quadrotor **q = &b.quad[t * N_DIST + (unsigned)d];
            npgpe_status s = npgpe_quadrotor_create(q, distance_id[d]);
            if (s == NPGPE_OK)
                s = npgpe_quadrotor_use_reference(*q, b.reference);
            if (s != NPGPE_OK) {
                fprintf(stderr, "npgpe_quadrotor_create: %s\n", npgpe_status_string(s));
                return 1;
            }
        }
    if (cost)
        return measure_cost(&b, &cli, repeats);
    if (calibration)
        return run_calibration(&b, &cli);
    double J0[N_DIST];
    for (int d = 0; d < N_DIST; ++d) {
        b.dist = d;
        J0[d] = flight_return(&b, rho0);
        if (!isfinite(J0[d]))
            return 1;
    }
    if (grid)
        return run_alpha_grid(&b, &cli, repeats, J0);
#define RES(d, m, k) (&res[((size_t)(d) * N_METHODS + (size_t)(m)) * repeats + (k)])
    for (size_t i = 0; i < n_res; ++i) {
        res[i].curve = malloc((b.iterations + 1) * sizeof(double));
        res[i].means = malloc((b.iterations + 1) * DIM * sizeof(double));
        if (!res[i].curve || !res[i].means) {
            fprintf(stderr, "out of memory\n");
            return 1;
        }
        for (size_t it = 0; it <= b.iterations; ++it)
            res[i].curve[it] = NAN;
    }

    paper_progress prog;
    paper_progress_init(&prog, "npgpe-table2");
    fprintf(stderr, "[npgpe-table2] setting %s, %s reference, master seed %llu, %u threads, %zu "
            "flights per step, %zu iterations, %zu seed(s) per method\n",
            paper_setting_name(cli.setting), b.reference_name, (unsigned long long)cli.seed,
            cli.threads, b.batch, b.iterations, repeats);
    const double t0 = paper_now(), cpu0 = paper_cpu_seconds();
    size_t n_on = 0;
    for (int m = 0; m < N_METHODS; ++m)
        n_on += (size_t)method_on[m];
    const double total = (double)(N_DIST * n_on * repeats) * (double)b.iterations;
    size_t configs_done = 0;
    for (int d = 0; d < N_DIST; ++d)
        for (int m = 0; m < N_METHODS; ++m)
            for (size_t k = 0; k < repeats && method_on[m]; ++k) {
                const double before = (double)configs_done++ * (double)b.iterations;
                if (run_config(&b, m, d, alpha_of(m, d), run_seed(cli.seed, m, d, k),
                               RES(d, m, k), &prog, before, total))
                    return 1;
            }
    const double wall = paper_now() - t0, cpu = paper_cpu_seconds() - cpu0;
    char times[96];
    paper_progress_finish(&prog, t0, cpu0, times, sizeof times);
    double flown = 0.0;
    for (size_t i = 0; i < n_res; ++i)
        if (res[i].curve && method_on[(i / repeats) % N_METHODS])
            flown += (double)res[i].flights + (double)res[i].steps + 1.0;

    /* Learning curves. */
    FILE *f = paper_open_out(cli.out, "table2.csv");
    if (!f)
        return 1;
    fprintf(f, "distance,method,label,alpha,repeat,seed,iteration,return_of_mean,k_x,k_y,k_z,"
            "k_phi,k_theta,k_psi\n");
    for (int d = 0; d < N_DIST; ++d)
        for (int m = 0; m < N_METHODS; ++m)
            for (size_t k = 0; k < repeats && method_on[m]; ++k) {
                const config_result *r = RES(d, m, k);
                for (size_t it = 0; it <= r->steps; ++it) {
                    const double *mu = &r->means[it * DIM];
                    fprintf(f, "%s,%s,\"%s\",%g,%zu,%llu,%zu,%.10g", distance_key[d],
                            methods[m].key, methods[m].label, alpha_of(m, d), k,
                            (unsigned long long)r->seed, it, r->curve[it]);
                    for (int i = 0; i < DIM; ++i)
                        fprintf(f, ",%.8g", mu[i]);
                    fprintf(f, "\n");
                }
            }
    fclose(f);
    /* The table: seed 0 as the paper's single run, and the spread over the seeds. */
    const int spread = repeats > 1;
    const size_t cols = spread ? 12 : 11;
    paper_table t;
    paper_table_init(&t, cols);
    char spread_head[64];
    snprintf(spread_head, sizeof spread_head, "R(final), %zu seeds: mean ± 95%% CI [min, max]",
             repeats);
    const char *head[12] = {"distance", "method", "step size", "R(ρ0)", "R(final mean)",
                            "improvement", spread_head, "paper R (ρ0 → final)",
                            "paper improvement", "final gains [k_x, k_y, k_z, k_φ, k_θ, k_ψ]",
                            "Newton steps: Ĥ modified, shortened, rejected", "flights"};
    for (size_t c = 0, o = 0; c < 12; ++c) {
        if (c == 6 && !spread)
            continue;
        paper_table_cell(&t, 0, o++, "%s", head[c]);
    }
    size_t row = 1;
    const config_result *best[N_DIST];
    int best_m[N_DIST];
    size_t best_k[N_DIST];
    double *finals = malloc(repeats * sizeof *finals);
    for (int d = 0; d < N_DIST; ++d) {
        best[d] = NULL;
        best_m[d] = 0;
        best_k[d] = 0;
        for (int m = 0; m < N_METHODS; ++m) {
            if (!method_on[m])
                continue;
            const config_result *r = RES(d, m, 0);
            size_t modified = 0, shortened = 0, rejected = 0, steps = 0;
            for (size_t k = 0; k < repeats; ++k) {
                const config_result *rk = RES(d, m, k);
                finals[k] = final_return(rk);
                modified += rk->modified;
                shortened += rk->shortened;
                rejected += rk->rejected;
                steps += rk->steps;
                if (!best[d] || finals[k] > final_return(best[d])) {
                    best[d] = rk;
                    best_m[d] = m;
                    best_k[d] = k;
                }
            }
            const double Jf = final_return(r);
            const double *mu = &r->means[r->steps * DIM];
            size_t c = 0;
            paper_table_cell(&t, row, c++, "%s", distance_text[d]);
            paper_table_cell(&t, row, c++, "%s", methods[m].label);
            if (methods[m].method == NPGPE_NEWTON)
                paper_table_cell(&t, row, c++, "none");
            else
                paper_table_cell(&t, row, c++, "α = %g", alpha_of(m, d));
            paper_table_cell(&t, row, c++, "%.4g", J0[d]);
            paper_table_cell(&t, row, c++, "%.4g%s", Jf, r->stopped ? " (stopped)" : "");
            paper_table_cell(&t, row, c++, "%+.1f%%", 100.0 * (Jf - J0[d]) / fabs(J0[d]));
            if (spread)
                spread_cell(&t, row, c++, finals, repeats, J0[d]);
            if (isfinite(methods[m].paper[d])) {
                paper_table_cell(&t, row, c++, "%g → %g", paper_rho0[d], methods[m].paper[d]);
                paper_table_cell(&t, row, c++, "%+.1f%%",
                                 100.0 * (methods[m].paper[d] - paper_rho0[d]) / fabs(paper_rho0[d]));
            } else {
                paper_table_cell(&t, row, c++, "– (not in the paper)");
                paper_table_cell(&t, row, c++, "–");
            }
            paper_table_cell(&t, row, c++, "[%.3g, %.3g, %.3g, %.3g, %.3g, %.3g]", mu[0], mu[1],
                             mu[2], mu[3], mu[4], mu[5]);
            if (methods[m].method == NPGPE_NEWTON && methods[m].step_control != NPGPE_STEP_UNIT)
                paper_table_cell(&t, row, c++, "%zu, %zu, %zu of %zu", modified, shortened,
                                 rejected, steps);
            else if (methods[m].method == NPGPE_NEWTON)
                paper_table_cell(&t, row, c++, "%zu of %zu", modified, steps);
            else
                paper_table_cell(&t, row, c++, "–");
            paper_table_cell(&t, row, c++, "%zu", r->flights);
            ++row;
        }
    }
    free(finals);
    paper_text out = {0};
    paper_text_printf(&out, "### Table II — quadrotor PD gains (%s setting, %s reference)\n\n",
                      paper_setting_name(cli.setting), b.reference_name);
    paper_table_render(&t, &out);
    paper_text_printf(&out,
        "\nReturn R = −Σ_k d(ξ_k, ξ̃_k) of one deterministic 40 s flight of the library's "
        "quadrotor (OS4 parameters, rk8pd, 0.01 s control period, γ = 1) on its %s "
        "reference, for ρ0 = [1, −1, 80, 0.8, 0.8, 1.6] and for the mean after the last of "
        "%zu iterations; improvement = (R_final − R(ρ0)) / |R(ρ0)|. R(final mean), its "
        "improvement and the final gains are those of seed 0%s. Ĥ modified = Newton steps "
        "whose Hessian estimate was not negative definite and was modified to keep an ascent "
        "direction, and for the step controls those they shortened or rejected%s; flights = "
        "flights the optimizer asked for in seed 0's run (candidate means included, not the "
        "one flight of the mean per iteration that draws the learning curve). Rows without a "
        "paper value are the library's options beyond the paper (NPGPE_STEP_TRUST_REGION, "
        "NPGPE_STEP_LINE_SEARCH, antithetic sampling, NPGPE_ESTIMATOR_REGRESSION); they draw "
        "the seeds of N-PGPE(b_H*). Σ = 0.01² I, %zu flights per step for every method "
        "(N-PGPE: %zu for the gradient, %zu for the Hessian); PGPE and natural PGPE with %s "
        "step sizes, N-PGPE with none; optimal gradient baseline everywhere. Master seed %llu, "
        "%u threads, %s; %.4g flights, %.1f flights/s wall, %.1f per CPU-second.\n\n",
        b.reference_name, b.iterations,
        spread ? "; the next column gives the mean and 95 % Student-t interval over the seeds"
               : ", a single run per method as in the paper",
        spread ? " (all seeds)" : "", b.batch, b.batch / 2, b.batch - b.batch / 2,
        use_paper_alpha ? "the paper's" : "the re-tuned (--alpha-grid)",
        (unsigned long long)cli.seed, cli.threads, times, flown, flown / wall, flown / cpu);
    paper_emit(cli.out, "table2.md", out.data);
    paper_text_free(&out);
    paper_table_free(&t);

    /* The flights of rho0 and of the best final gains, for Figure 4 and the 3-D plot. */
    for (int d = 0; d < N_DIST && n_on > 0; ++d) {
        const config_result *r = best[d];
        char label[96];
        snprintf(label, sizeof label, "%s final mean (%s, seed %zu)", methods[best_m[d]].label,
                 distance_key[d], best_k[d]);
        if (write_flights(&cli, b.quad[d], d, &r->means[r->steps * DIM], label))
            fprintf(stderr, "[npgpe-table2] could not write the %s flight\n", distance_key[d]);
    }

    if (paper_plot(&cli, "table2.py") == 0)
        fprintf(stderr, "[npgpe-table2] wrote %s/table2.png and %s/table2_flight.png\n", cli.out,
                cli.out);
    for (size_t i = 0; i < (size_t)cli.threads * N_DIST; ++i)
        npgpe_quadrotor_destroy(b.quad[i]);
    for (size_t i = 0; i < n_res; ++i) {
        free(res[i].curve);
        free(res[i].means);
    }
    free(res);
    free(b.quad);
    free(b.theta);
    free(b.ret);
    return 0;
}
