/*
 * bench_optimizer: what the optimizer costs next to the least work it must do.
 *
 * Prints rows of one Markdown table, | measure | libnpgpe | floor | ratio |
 * target |, for the sections asked on the command line (all by default):
 *
 *   ops        ns per ask (npgpe_sample) and per tell (npgpe_report_return)
 *              and us per step, d in {1, 6, 20, 100}, each method, next to
 *              their floors timed in this binary: d Gaussian draws (GSL
 *              mt19937, ziggurat, as the library draws), the multiply-adds of
 *              the g / G accumulation with Eigen (d for a gradient sample, d^2
 *              for a Hessian one), and an eigen-decomposition of the step's
 *              own d x d Hessian estimate by Eigen's SelfAdjointEigenSolver,
 *              beside the library's own allocation-free tridiagonal QL solver
 *              and the cyclic Jacobi solver it replaced (cyclic_jacobi.hpp).
 *   large      the Newton step at d = 1000 (batch 400) against Eigen's
 *              solver, the tell against its floor, and the memory a handle of
 *              that size holds (RSS of a fresh process before and after
 *              npgpe_create, and its growth during a batch and a step).
 *   amortized  ask + tell + step / batch per sample at d = 6, batch 1000,
 *              single calls and batch calls, against the sum of the floors.
 *   rss        peak RSS (ru_maxrss of a fresh process) of one Newton batch of
 *              10^2, 10^4 and 10^6 samples at d = 6, max_pending 16, told as
 *              they are asked, and its RSS growth during the batch.
 *   models     one 40 s quadrotor flight and one 30-step scalar LQR episode.
 *   table1 R N1,N2,..  (not in "all") the Table I loop of npgpe-table1 on one
 *              thread, R runs per cell, printing tab-separated
 *              "table1 method N runs steps episodes seconds" lines for
 *              python_alternative.py; the returns from npgpe_lqr_return, or
 *              (--host-lqr, --host-batch) from the host's own scalar loop.
 *   table1-profile N  (not in "all") per sample, the batch ask, the host's
 *              rollout, the batch tell and the step of N-PGPE at N.
 *
 * Times are CPU seconds of this thread (bench_now: other processes on a shared
 * machine do not count). Every ratio is taken within one round (library and
 * floor timed back to back) and the median over rounds is printed: absolute
 * times drift, ratios much less. --quick shortens every section; --dim and
 * --method restrict the ops section.
 *
 * A benchmark, not a test: tests/bench/run.sh runs it with the Python
 * alternative and prints the whole table.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <npgpe.h>

#include "bench_floors.h"

static int quick = 0;
static size_t only_dim = 0;      /* --dim D: ops for this d only */
static int only_method = -1;     /* --method pgpe|natural|newton: ops for this method only */
static volatile double sink;

/* ---- small utilities ------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "bench_optimizer: out of memory\n");
        exit(1);
    }
    return p;
}

static void check(npgpe_status s, const npgpe *h, const char *what)
{
    if (s != NPGPE_OK) {
        fprintf(stderr, "bench_optimizer: %s: %s: %s\n", what, npgpe_status_string(s),
                npgpe_last_error(h));
        exit(1);
    }
}

/* The cost of reading the clock, subtracted from single-call timings. */
static double clock_overhead(void)
{
    double v[101];
    for (int i = 0; i < 101; ++i) {
        const double t0 = bench_now();
        v[i] = bench_now() - t0;
    }
    return median(v, 101);
}

static const char *method_name(npgpe_method m)
{
    return m == NPGPE_PGPE ? "PGPE" : m == NPGPE_NATURAL ? "natural" : "Newton";
}

static void row(const char *measure, const char *lib, const char *floor, const char *ratio,
                const char *target)
{
    printf("| %s | %s | %s | %s | %s |\n", measure, lib, floor, ratio, target);
    fflush(stdout);
}

/* ---- the objective of the optimizer sections ---------------------------- */

/* A dense concave quadratic R = -(theta - 1)^T M (theta - 1), M = I + L L^T / d,
 * so that the Hessian estimate is a dense matrix (a sparse one would spare the
 * eigensolvers work). Its cost is never timed. */
typedef struct {
    size_t d;
    double *M, *e;
} quadratic;

static quadratic quadratic_make(size_t d, gsl_rng *r)
{
    quadratic q = {d, xmalloc(d * d * sizeof(double)), xmalloc(d * sizeof(double))};
    double *L = xmalloc(d * d * sizeof(double));
    for (size_t i = 0; i < d * d; ++i)
        L[i] = gsl_ran_gaussian_ziggurat(r, 1.0);
    for (size_t i = 0; i < d; ++i)
        for (size_t j = 0; j < d; ++j) {
            double s = i == j ? 1.0 : 0.0;
            for (size_t k = 0; k < d; ++k)
                s += L[i * d + k] * L[j * d + k] / (double)d;
            q.M[i * d + j] = s;
        }
    free(L);
    return q;
}

static double quadratic_return(const quadratic *q, const double *theta)
{
    for (size_t i = 0; i < q->d; ++i)
        q->e[i] = theta[i] - 1.0;
    double r = 0.0;
    for (size_t i = 0; i < q->d; ++i) {
        double s = 0.0;
        for (size_t j = 0; j < q->d; ++j)
            s += q->M[i * q->d + j] * q->e[j];
        r -= q->e[i] * s;
    }
    return r;
}

static npgpe *make_handle(npgpe_method m, size_t d, size_t batch, size_t max_pending, uint64_t seed)
{
    double *mu0 = xmalloc(d * sizeof(double)), *sigma = xmalloc(d * sizeof(double));
    for (size_t i = 0; i < d; ++i) {
        mu0[i] = 0.0;
        sigma[i] = 0.1;
    }
    npgpe *h = NULL;
    check(npgpe_create(&h, m, d, mu0, sigma, batch, seed), NULL, "npgpe_create");
    if (m != NPGPE_NEWTON)
        check(npgpe_set_step_size(h, m == NPGPE_PGPE ? 1e-3 : 0.1), h, "npgpe_set_step_size");
    check(npgpe_set_max_pending(h, max_pending), h, "npgpe_set_max_pending");
    free(mu0);
    free(sigma);
    return h;
}

/* ---- ops: ask, tell, step against their floors ---------------------------- */

typedef struct {
    double ask_ns, ask_floor_ns, ask_ratio;
    double tell_ns, tell_floor_ns, tell_ratio;
    double step_us, step_floor_us, step_ratio;   /* floor: SAES (Newton) or axpy */
    double ql_us, ql_ratio;                       /* Newton only: the library's solver / SAES */
    double jacobi_us, jacobi_ratio;               /* Newton only: the former solver / SAES */
    double agreement;                             /* Newton: SAES vs QL and Jacobi eigenvalues */
} op_costs;
enum { NCOSTS = 13 }; /* the medians of op_costs */

/* Rounds of: the ask floor, `batch` asks, the tell floor, `batch` tells, the
 * step, the eigen floors on that step's Hessian estimate. */
static op_costs measure_ops(npgpe_method m, size_t d, size_t batch, double budget, uint64_t seed)
{
    enum { MAX_ROUNDS = 400 };
    const size_t min_rounds = d >= 1000 ? 3 : quick ? 3 : 7;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, (unsigned long)seed);
    quadratic q = quadratic_make(d, r);
    npgpe *h = make_handle(m, d, batch, batch, seed);
    double *thetas = xmalloc(batch * d * sizeof(double)), *rets = xmalloc(batch * sizeof(double));
    double *draws = xmalloc(batch * d * sizeof(double)), *H = xmalloc(d * d * sizeof(double));
    uint64_t *ids = xmalloc(batch * sizeof(uint64_t));
    for (size_t n = 0; n < batch * d; ++n)
        draws[n] = gsl_ran_gaussian_ziggurat(r, 1.0);
    for (size_t n = 0; n < batch; ++n)
        rets[n] = -1.0 - gsl_rng_uniform(r);
    bench_floor *f = bench_floor_create(d, batch, draws, rets);
    if (!f) {
        fprintf(stderr, "bench_optimizer: out of memory\n");
        exit(1);
    }
    const double clk = clock_overhead();
    /* Newton under double sampling: half the tells feed the gradient (d), half the Hessian (d^2). */
    const int newton = m == NPGPE_NEWTON;

    static double v[NCOSTS][MAX_ROUNDS]; /* per round, in the order of median_of below */
    size_t rounds = 0;
    const double start = bench_now();
    while (rounds < MAX_ROUNDS && (rounds < min_rounds || bench_now() - start < budget)) {
        double t0 = bench_now();
        for (size_t n = 0; n < batch * d; ++n)
            draws[n] = gsl_ran_gaussian_ziggurat(r, 1.0);
        const double t_ask_floor = bench_now() - t0;
        t0 = bench_now();
        for (size_t n = 0; n < batch; ++n)
            check(npgpe_sample(h, thetas + n * d, ids + n), h, "npgpe_sample");
        const double t_ask = bench_now() - t0;
        for (size_t n = 0; n < batch; ++n)
            rets[n] = quadratic_return(&q, thetas + n * d);
        const double t_axpy = bench_floor_axpy(f, batch);
        const double t_rank1 = newton ? bench_floor_rank1(f, batch) : t_axpy;
        const double t_tell_floor = newton ? 0.5 * (t_axpy + t_rank1) : t_axpy;
        t0 = bench_now();
        for (size_t n = 0; n < batch; ++n)
            check(npgpe_report_return(h, ids[n], rets[n]), h, "npgpe_report_return");
        const double t_tell = bench_now() - t0;
        t0 = bench_now();
        check(npgpe_step(h), h, "npgpe_step");
        const double t_step = fmax(bench_now() - t0 - clk, 1e-9);
        double t_step_floor, t_jacobi = 0.0, t_ql = 0.0;
        if (newton) {
            check(npgpe_get_hessian(h, H), h, "npgpe_get_hessian");
            bench_floor_set_matrix(f, H);
            /* Repeat so that the loop lasts at least ~20 us; keep the first
             * estimate's count for both solvers. */
            size_t reps = 1;
            double t = bench_floor_eigen_saes(f, 1);
            while (t * (double)reps < 2e-5 && reps < 100000)
                reps *= 2;
            t_step_floor = bench_floor_eigen_saes(f, reps) / (double)reps;
            t_ql = bench_floor_eigen_library(f, reps) / (double)reps;
            /* O(sweeps d^3): minutes per round at d = 1000. */
            t_jacobi = d <= 200 ? bench_floor_eigen_jacobi(f, reps) / (double)reps : 0.0;
        } else {
            /* mu += alpha g: d multiply-adds. */
            size_t reps = 64;
            t_step_floor = bench_floor_axpy(f, reps) / (double)reps;
        }
        const double row[NCOSTS] = {
            1e9 * t_ask / (double)batch, 1e9 * t_ask_floor / (double)batch, t_ask / t_ask_floor,
            1e9 * t_tell / (double)batch, 1e9 * t_tell_floor / (double)batch, t_tell / t_tell_floor,
            1e6 * t_step, 1e6 * t_step_floor, t_step / t_step_floor,
            1e6 * t_jacobi, newton ? t_jacobi / t_step_floor : 0.0,
            1e6 * t_ql, newton ? t_ql / t_step_floor : 0.0,
        };
        for (int k = 0; k < NCOSTS; ++k)
            v[k][rounds] = row[k];
        ++rounds;
    }
    op_costs c;
    double *const median_of[NCOSTS] = {
        &c.ask_ns, &c.ask_floor_ns, &c.ask_ratio, &c.tell_ns, &c.tell_floor_ns, &c.tell_ratio,
        &c.step_us, &c.step_floor_us, &c.step_ratio, &c.jacobi_us, &c.jacobi_ratio, &c.ql_us, &c.ql_ratio,
    };
    for (int k = 0; k < NCOSTS; ++k)
        *median_of[k] = median(v[k], rounds);
    c.agreement = newton ? bench_floor_eigen_agreement(f) : 0.0;
    bench_floor_destroy(f);
    npgpe_destroy(h);
    gsl_rng_free(r);
    free(thetas);
    free(rets);
    free(draws);
    free(H);
    free(ids);
    free(q.M);
    free(q.e);
    return c;
}

static void section_ops(void)
{
    static const size_t dims[] = {1, 6, 20, 100};
    static const npgpe_method methods[] = {NPGPE_PGPE, NPGPE_NATURAL, NPGPE_NEWTON};
    char a[96], b[160], c[64], m[96];
    for (size_t i = 0; i < sizeof dims / sizeof dims[0]; ++i)
        for (size_t j = 0; j < 3; ++j) {
            const size_t d = dims[i];
            const npgpe_method me = methods[j];
            if ((only_dim && d != only_dim) || (only_method >= 0 && (int)me != only_method))
                continue;
            const size_t batch = d >= 100 && me == NPGPE_NEWTON ? 400 : 1000;
            const op_costs k = measure_ops(me, d, batch, quick ? 0.05 : 0.4, 1000 + 10 * d + j);
            snprintf(m, sizeof m, "ask, d=%zu, %s (ns)", d, method_name(me));
            snprintf(a, sizeof a, "%.1f", k.ask_ns);
            snprintf(b, sizeof b, "%.1f (%zu ziggurat draws)", k.ask_floor_ns, d);
            snprintf(c, sizeof c, "%.2f", k.ask_ratio);
            row(m, a, b, c, "");
            snprintf(m, sizeof m, "tell, d=%zu, %s (ns)", d, method_name(me));
            snprintf(a, sizeof a, "%.1f", k.tell_ns);
            if (me == NPGPE_NEWTON)
                snprintf(b, sizeof b, "%.1f (mean of %zu and %zu multiply-adds)", k.tell_floor_ns,
                         d, d * d);
            else
                snprintf(b, sizeof b, "%.1f (%zu multiply-adds)", k.tell_floor_ns, d);
            snprintf(c, sizeof c, "%.2f", k.tell_ratio);
            row(m, a, b, c, "");
            snprintf(m, sizeof m, "step, d=%zu, %s (us)", d, method_name(me));
            snprintf(a, sizeof a, "%.3f", k.step_us);
            if (me == NPGPE_NEWTON) {
                snprintf(b, sizeof b, "%.3f Eigen SAES (solvers alone: library QL %.3f, former Jacobi %.3f)",
                         k.step_floor_us, k.ql_us, k.jacobi_us);
                snprintf(c, sizeof c, "%.2f (QL %.2f, Jacobi %.2f)", k.step_ratio, k.ql_ratio,
                         k.jacobi_ratio);
                if (k.agreement > 1e-9) {
                    fprintf(stderr, "bench_optimizer: the eigensolvers disagree by %g at d = %zu\n",
                            k.agreement, d);
                    exit(1);
                }
            } else {
                snprintf(b, sizeof b, "%.3f (%zu multiply-adds)", k.step_floor_us, d);
                snprintf(c, sizeof c, "%.1f", k.step_ratio);
            }
            row(m, a, b, c, me == NPGPE_NEWTON && d == 100 ? "<= 1.5 (step / SAES)" : "");
        }
}

/* ---- amortized cost per sample --------------------------------------------- */

static void section_amortized(void)
{
    enum { D = 6, BATCH = 1000, MAX_ROUNDS = 400 };
    static const npgpe_method methods[] = {NPGPE_NEWTON, NPGPE_NATURAL, NPGPE_PGPE};
    char a[96], b[128], c[64], m[128];
    for (size_t j = 0; j < 3; ++j) {
        const npgpe_method me = methods[j];
        for (int batched = 0; batched <= 1; ++batched) {
            /* The floor per sample: the ask and tell floors and a share of the
             * eigen-decomposition, each timed in the same round. */
            gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
            gsl_rng_set(r, 77u + (unsigned)j);
            quadratic q = quadratic_make(D, r);
            npgpe *h = make_handle(me, D, BATCH, BATCH, 5 + j);
            static double thetas[BATCH * D], rets[BATCH], draws[BATCH * D], H[D * D];
            static uint64_t ids[BATCH];
            static double ratio[MAX_ROUNDS], lib[MAX_ROUNDS], flo[MAX_ROUNDS];
            for (size_t n = 0; n < BATCH * D; ++n)
                draws[n] = gsl_ran_gaussian_ziggurat(r, 1.0);
            for (size_t n = 0; n < BATCH; ++n)
                rets[n] = -1.0;
            bench_floor *f = bench_floor_create(D, BATCH, draws, rets);
            size_t rounds = 0;
            const double start = bench_now(), budget = quick ? 0.1 : 1.0;
            while (rounds < MAX_ROUNDS && (rounds < 5 || bench_now() - start < budget)) {
                double t0 = bench_now();
                if (batched)
                    check(npgpe_sample_batch(h, BATCH, thetas, ids), h, "npgpe_sample_batch");
                else
                    for (size_t n = 0; n < BATCH; ++n)
                        check(npgpe_sample(h, thetas + n * D, ids + n), h, "npgpe_sample");
                double t_lib = bench_now() - t0;
                for (size_t n = 0; n < BATCH; ++n)
                    rets[n] = quadratic_return(&q, thetas + n * D);
                t0 = bench_now();
                if (batched)
                    check(npgpe_report_batch(h, BATCH, ids, rets), h, "npgpe_report_batch");
                else
                    for (size_t n = 0; n < BATCH; ++n)
                        check(npgpe_report_return(h, ids[n], rets[n]), h, "npgpe_report_return");
                check(npgpe_step(h), h, "npgpe_step");
                t_lib += bench_now() - t0;

                t0 = bench_now();
                for (size_t n = 0; n < BATCH * D; ++n)
                    draws[n] = gsl_ran_gaussian_ziggurat(r, 1.0);
                double t_floor = bench_now() - t0;
                const double t_axpy = bench_floor_axpy(f, BATCH);
                if (me == NPGPE_NEWTON) {
                    t_floor += 0.5 * (t_axpy + bench_floor_rank1(f, BATCH));
                    check(npgpe_get_hessian(h, H), h, "npgpe_get_hessian");
                    bench_floor_set_matrix(f, H);
                    t_floor += bench_floor_eigen_saes(f, 16) / 16.0;
                } else {
                    t_floor += t_axpy + bench_floor_axpy(f, 16) / 16.0;
                }
                lib[rounds] = 1e9 * t_lib / BATCH;
                flo[rounds] = 1e9 * t_floor / BATCH;
                ratio[rounds] = t_lib / t_floor;
                ++rounds;
            }
            snprintf(m, sizeof m, "per sample (ask + tell + step/batch), d=6, batch 1000, %s, %s (ns)",
                     method_name(me), batched ? "batch calls" : "single calls");
            snprintf(a, sizeof a, "%.1f", median(lib, rounds));
            snprintf(b, sizeof b, "%.1f (draws + multiply-adds + %s/1000)", median(flo, rounds),
                     me == NPGPE_NEWTON ? "SAES" : "axpy");
            snprintf(c, sizeof c, "%.2f", median(ratio, rounds));
            row(m, a, b, c, me == NPGPE_NEWTON ? "<= 1.5" : "");
            bench_floor_destroy(f);
            npgpe_destroy(h);
            gsl_rng_free(r);
            free(q.M);
            free(q.e);
        }
    }
}

/* ---- peak RSS against the batch size --------------------------------------- */

/* Resident set size now, in KiB. */
static long rss_now(void)
{
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f)
        return -1;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
        resident = -1;
    fclose(f);
    return resident < 0 ? -1 : resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/* Child: one Newton step over a batch of `batch` at d = dim, told as it goes.
 * Prints the peak RSS and the RSS before the handle, after set-up and after
 * the step (KiB). */
static int rss_child(size_t batch, size_t dim)
{
    long before = rss_now(), set_up = before, after = before;
    if (batch > 0) {
        enum { PENDING = 16 };
        const size_t D = dim;
        gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
        quadratic q = quadratic_make(D, r);
        double *thetas = xmalloc(PENDING * D * sizeof(double)), rets[PENDING];
        uint64_t ids[PENDING];
        before = rss_now();
        npgpe *h = make_handle(NPGPE_NEWTON, D, batch, PENDING, 3);
        set_up = rss_now();
        for (size_t done = 0; done < batch;) {
            const size_t k = batch - done < PENDING ? batch - done : PENDING;
            check(npgpe_sample_batch(h, k, thetas, ids), h, "npgpe_sample_batch");
            for (size_t n = 0; n < k; ++n)
                rets[n] = quadratic_return(&q, thetas + n * D);
            check(npgpe_report_batch(h, k, ids, rets), h, "npgpe_report_batch");
            done += k;
        }
        check(npgpe_step(h), h, "npgpe_step");
        after = rss_now();
        npgpe_destroy(h);
        gsl_rng_free(r);
        free(thetas);
        free(q.M);
        free(q.e);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("%ld %ld %ld %ld\n", ru.ru_maxrss, before, set_up, after);
    return 0;
}

/* Peak RSS, and RSS before the handle, after set-up and after the batch, in
 * KiB, of a fresh process running rss_child(batch, dim). */
typedef struct {
    long peak, before, set_up, after;
} rss_sample;

static int rss_of(size_t batch, size_t dim, rss_sample *out)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    const pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        char arg[32], arg_dim[32];
        snprintf(arg, sizeof arg, "%zu", batch);
        snprintf(arg_dim, sizeof arg_dim, "%zu", dim);
        dup2(fd[1], STDOUT_FILENO);
        close(fd[0]);
        close(fd[1]);
        execl("/proc/self/exe", "bench_optimizer", "--rss-child", arg, arg_dim, (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    char buf[128] = {0};
    ssize_t n = read(fd[0], buf, sizeof buf - 1);
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (n <= 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
        sscanf(buf, "%ld %ld %ld %ld", &out->peak, &out->before, &out->set_up, &out->after) != 4) {
        fprintf(stderr, "bench_optimizer: the RSS child failed\n");
        exit(1);
    }
    return 0;
}

static void section_rss(void)
{
    rss_sample base, small, s;
    rss_of(0, 6, &base);
    rss_of(100, 6, &small);
    static const size_t batches[] = {100, 10000, 1000000};
    char a[96], b[128], c[64], m[128];
    for (size_t i = 0; i < 3; ++i) {
        if (i == 0)
            s = small;
        else
            rss_of(batches[i], 6, &s);
        snprintf(m, sizeof m, "peak RSS, Newton d=6, batch 10^%d, max_pending 16, told as asked (KiB)",
                 i == 0 ? 2 : i == 1 ? 4 : 6);
        snprintf(a, sizeof a, "%ld (RSS %+ld during the batch)", s.peak, s.after - s.set_up);
        snprintf(b, sizeof b, "%ld at batch 10^2; %ld without a handle", small.peak, base.peak);
        snprintf(c, sizeof c, "%.3f", (double)s.peak / (double)small.peak);
        row(m, a, b, c, "flat (1.00)");
    }
}

/* ---- large: the Newton step at d = 1000 ------------------------------------ */

static void section_large(void)
{
    enum { D = 1000, BATCH = 400 };
    char a[96], b[192], c[96], m[128];
    const op_costs k = measure_ops(NPGPE_NEWTON, D, BATCH, 0.0, 7);
    snprintf(m, sizeof m, "step, d=%d, Newton, batch %d (ms)", D, BATCH);
    snprintf(a, sizeof a, "%.1f", 1e-3 * k.step_us);
    snprintf(b, sizeof b, "%.1f Eigen SAES (library QL alone %.1f)", 1e-3 * k.step_floor_us,
             1e-3 * k.ql_us);
    snprintf(c, sizeof c, "%.2f (QL %.2f)", k.step_ratio, k.ql_ratio);
    row(m, a, b, c, "");
    snprintf(m, sizeof m, "tell, d=%d, Newton (us)", D);
    snprintf(a, sizeof a, "%.1f", 1e-3 * k.tell_ns);
    snprintf(b, sizeof b, "%.1f (mean of %d and %d multiply-adds)", 1e-3 * k.tell_floor_ns, D, D * D);
    snprintf(c, sizeof c, "%.2f", k.tell_ratio);
    row(m, a, b, c, "");
    rss_sample s;
    rss_of(BATCH, D, &s);
    const double matrix_kib = (double)D * D * sizeof(double) / 1024.0;
    snprintf(m, sizeof m, "memory of a Newton handle, d=%d, batch %d, max_pending 16 (KiB)", D, BATCH);
    snprintf(a, sizeof a, "%ld (RSS %+ld during batch and step; peak %ld)", s.set_up - s.before,
             s.after - s.set_up, s.peak);
    snprintf(b, sizeof b, "%.0f (one d x d matrix of doubles)", matrix_kib);
    snprintf(c, sizeof c, "%.1f matrices", (double)(s.set_up - s.before) / matrix_kib);
    row(m, a, b, c, "");
}

/* ---- models ------------------------------------------------------------------- */

/* An n x m LQR (row-major arrays) and its rollout as a host writes it in
 * plain C: the arithmetic of npgpe_lqr_return (u = K x, x^T Q x + u^T R u,
 * A x + B u per step), the floor of the bundled model. */
typedef struct {
    size_t n, m, T;
    double gamma;
    const double *A, *B, *Q, *R, *x0;
} host_lqr;

static double host_lqr_return(const host_lqr *p, const double *K)
{
    enum { MAX = 16 };
    const size_t n = p->n, m = p->m;
    double x[MAX], u[MAX], next[MAX], w = 1.0, J = 0.0;
    if (n == 1 && m == 1) { /* what a host writes for the scalar case */
        const double a = p->A[0], b = p->B[0], q = p->Q[0], r = p->R[0], k = K[0];
        double z = p->x0[0];
        for (size_t t = 0; t < p->T; ++t) {
            const double v = k * z;
            J -= w * (z * (q * z) + v * (r * v));
            z = a * z + b * v;
            w *= p->gamma;
        }
        return J;
    }
    for (size_t i = 0; i < n; ++i)
        x[i] = p->x0[i];
    for (size_t t = 0; t < p->T; ++t) {
        for (size_t i = 0; i < m; ++i) {
            double s = 0.0;
            for (size_t j = 0; j < n; ++j)
                s += K[i * n + j] * x[j];
            u[i] = s;
        }
        double r = 0.0;
        for (size_t i = 0; i < n; ++i) {
            double s = 0.0;
            for (size_t j = 0; j < n; ++j)
                s += p->Q[i * n + j] * x[j];
            r += x[i] * s;
        }
        for (size_t i = 0; i < m; ++i) {
            double s = 0.0;
            for (size_t j = 0; j < m; ++j)
                s += p->R[i * m + j] * u[j];
            r += u[i] * s;
        }
        J -= w * r;
        w *= p->gamma;
        for (size_t i = 0; i < n; ++i) {
            double s = 0.0;
            for (size_t j = 0; j < n; ++j)
                s += p->A[i * n + j] * x[j];
            for (size_t j = 0; j < m; ++j)
                s += p->B[i * m + j] * u[j];
            next[i] = s;
        }
        for (size_t i = 0; i < n; ++i)
            x[i] = next[i];
    }
    return J;
}

/* npgpe_lqr_return against host_lqr_return on gains near K = -0.5 I, timed
 * back to back in each round. */
static void lqr_row(const host_lqr *p, const char *measure)
{
    enum { ROUNDS = 15, MAX_GAIN = 64 };
    npgpe_lqr *lqr = NULL;
    if (npgpe_lqr_create(&lqr, p->n, p->m, p->A, p->B, p->Q, p->R, p->x0, p->gamma, p->T) != NPGPE_OK) {
        fprintf(stderr, "bench_optimizer: npgpe_lqr_create failed\n");
        exit(1);
    }
    double K[MAX_GAIN];
    for (size_t i = 0; i < p->m * p->n; ++i)
        K[i] = i % (p->n + 1) == 0 ? -0.5 : 0.0;
    const int episodes = quick ? 2000 : 20000;
    double lib[ROUNDS], host[ROUNDS], ratio[ROUNDS], ret = 0.0;
    for (int k = 0; k < ROUNDS; ++k) {
        double t0 = bench_now();
        for (int i = 0; i < episodes; ++i) {
            K[0] = -0.5 - 1e-6 * i;
            npgpe_lqr_return(lqr, K, &ret);
            sink += ret;
        }
        const double tl = bench_now() - t0;
        t0 = bench_now();
        for (int i = 0; i < episodes; ++i) {
            K[0] = -0.5 - 1e-6 * i;
            sink += host_lqr_return(p, K);
        }
        const double th = bench_now() - t0;
        lib[k] = 1e6 * tl / episodes;
        host[k] = 1e6 * th / episodes;
        ratio[k] = tl / th;
    }
    K[0] = -0.5;
    npgpe_lqr_return(lqr, K, &ret);
    if (fabs(ret - host_lqr_return(p, K)) > 1e-12 * fabs(ret)) {
        fprintf(stderr, "bench_optimizer: LQR mismatch %.17g vs %.17g\n", ret, host_lqr_return(p, K));
        exit(1);
    }
    char a[64], b[96], c[32];
    snprintf(a, sizeof a, "%.3f", median(lib, ROUNDS));
    snprintf(b, sizeof b, "%.3f (the same %zu steps as a plain C loop)", median(host, ROUNDS), p->T);
    snprintf(c, sizeof c, "%.2f", median(ratio, ROUNDS));
    row(measure, a, b, c, "<= 1.5");
    npgpe_lqr_destroy(lqr);
}

/* The paper's scalar LQR written by a host, as a floor for the bundled model. */
static double scalar_lqr_return(double theta)
{
    double x = 10.0, w = 1.0, J = 0.0;
    for (int t = 0; t < 30; ++t) {
        const double u = theta * x;
        J -= w * (x * x + u * u);
        x = x + u;
        w *= 0.95;
    }
    return J;
}

static void section_models(void)
{
    char a[64];
    npgpe_quadrotor *q = NULL;
    check(npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L1), NULL, "npgpe_quadrotor_create");
    const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};
    const int flights = quick ? 10 : 60;
    double *t = xmalloc((size_t)flights * sizeof *t), ret = 0.0;
    npgpe_quadrotor_return(q, rho0, &ret); /* warm-up */
    for (int i = 0; i < flights; ++i) {
        const double t0 = bench_now();
        npgpe_quadrotor_return(q, rho0, &ret);
        t[i] = bench_now() - t0;
        sink += ret;
    }
    snprintf(a, sizeof a, "%.0f", 1e6 * median(t, (size_t)flights));
    row("one 40 s quadrotor flight, rho0, rk8pd 1e-9, 4000 ZOH steps (us)", a,
        "see the SciPy row", "", "");
    npgpe_quadrotor_destroy(q);
    free(t);

    static const double one = 1.0, ten = 10.0;
    const host_lqr scalar = {1, 1, 30, 0.95, &one, &one, &one, &one, &ten};
    lqr_row(&scalar, "one scalar LQR episode, npgpe_lqr_return, T=30 (us)");
    /* A damped double integrator in x and a first-order y (3 states, 2 inputs). */
    static const double A3[9] = {1.0, 0.1, 0.0, 0.0, 0.98, 0.0, 0.0, 0.0, 0.9};
    static const double B3[6] = {0.0, 0.0, 0.1, 0.0, 0.0, 0.1};
    static const double Q3[9] = {1.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0};
    static const double R3[4] = {0.1, 0.02, 0.02, 0.1};
    static const double x3[3] = {1.0, 0.0, -1.0};
    const host_lqr three = {3, 2, 30, 0.95, A3, B3, Q3, R3, x3};
    lqr_row(&three, "one 3x2 LQR episode, npgpe_lqr_return, T=30 (us)");
}

/* ---- the Table I loop, for python_alternative.py ------------------------------------ */

typedef struct {
    const char *key;
    npgpe_method method;
    int b0, antithetic;
    double alpha;
    unsigned per_estimate; /* returns per step = per_estimate * N */
} t1_method;

static const t1_method t1_methods[] = {
    {"npgpe_bh", NPGPE_NEWTON, 0, 0, 0.0, 2},
    {"npgpe_0", NPGPE_NEWTON, 1, 0, 0.0, 2},
    {"natural_3", NPGPE_NATURAL, 0, 0, 3.0, 1},
    {"npgpe_bh_antithetic", NPGPE_NEWTON, 0, 1, 0.0, 2},
    {"pgpe_2e-4", NPGPE_PGPE, 0, 0, 2e-4, 1},
};

/* How a Table I run gets its returns. */
typedef enum {
    T1_LIBRARY = 0, /* npgpe_lqr_return per sample, as npgpe-table1 does */
    T1_HOST = 1,    /* the host's own scalar 30-step loop per sample */
    T1_BATCH = 2    /* batch calls, the host's loop vectorized over the batch */
} t1_returns;

/* The host's rollout of a block of policies, a loop over the block inside
 * each time step (which the compiler vectorizes). */
static void scalar_lqr_block(const double *theta, size_t k, double *ret)
{
    enum { B = 64 };
    for (size_t n0 = 0; n0 < k; n0 += B) {
        const size_t m = k - n0 < B ? k - n0 : B;
        double x[B], J[B];
        for (size_t i = 0; i < m; ++i) {
            x[i] = 10.0;
            J[i] = 0.0;
        }
        double w = 1.0;
        for (int t = 0; t < 30; ++t) {
            for (size_t i = 0; i < m; ++i) {
                const double u = theta[n0 + i] * x[i];
                J[i] -= w * (x[i] * x[i] + u * u);
                x[i] = x[i] + u;
            }
            w *= 0.95;
        }
        for (size_t i = 0; i < m; ++i)
            ret[n0 + i] = J[i];
    }
}

/* One run as paper_lqr_run does it (examples/paper/lqr_experiment.c). */
static size_t t1_run(const t1_method *m, size_t n, const npgpe_lqr *lqr, t1_returns mode,
                     double theta_star, uint64_t seed, size_t cap)
{
    enum { CHUNK = 4096 }; /* the default max_pending */
    static double thetas[CHUNK], rets[CHUNK];
    static uint64_t ids[CHUNK];
    const double mu0 = -0.1, sigma = 0.01;
    npgpe *h = NULL;
    const size_t batch = m->per_estimate * n;
    check(npgpe_create(&h, m->method, 1, &mu0, &sigma, batch, seed), NULL, "npgpe_create");
    if (m->method != NPGPE_NEWTON)
        check(npgpe_set_step_size(h, m->alpha), h, "npgpe_set_step_size");
    if (m->b0)
        check(npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), h, "npgpe_set_hessian_baseline");
    if (m->antithetic)
        check(npgpe_set_antithetic(h, 1), h, "npgpe_set_antithetic");
    size_t it = 1;
    for (; it <= cap; ++it) {
        if (mode == T1_BATCH) {
            for (size_t done = 0; done < batch;) {
                const size_t k = batch - done < CHUNK ? batch - done : CHUNK;
                check(npgpe_sample_batch(h, k, thetas, ids), h, "npgpe_sample_batch");
                scalar_lqr_block(thetas, k, rets);
                check(npgpe_report_batch(h, k, ids, rets), h, "npgpe_report_batch");
                done += k;
            }
        } else {
            for (size_t k = 0; k < batch; ++k) {
                double theta, ret;
                uint64_t id;
                check(npgpe_sample(h, &theta, &id), h, "npgpe_sample");
                if (mode == T1_HOST)
                    ret = scalar_lqr_return(theta);
                else
                    npgpe_lqr_return(lqr, &theta, &ret);
                check(npgpe_report_return(h, id, ret), h, "npgpe_report_return");
            }
        }
        if (npgpe_step(h) != NPGPE_OK)
            break;
        double mu;
        npgpe_get_mean(h, &mu);
        if (!isfinite(mu) || fabs(mu) > 1e3 || fabs(mu - theta_star) < 0.01)
            break;
    }
    npgpe_destroy(h);
    return it > cap ? cap : it;
}

static int section_table1(size_t runs, const char *sizes, const char *only, t1_returns mode)
{
    const double one = 1.0, x0 = 10.0;
    npgpe_lqr *lqr = NULL;
    check(npgpe_lqr_create(&lqr, 1, 1, &one, &one, &one, &one, &x0, 0.95, 30), NULL,
          "npgpe_lqr_create");
    double theta_star;
    check(npgpe_lqr_optimal_gain(lqr, &theta_star) == NPGPE_OK ? NPGPE_OK : NPGPE_EINTERNAL, NULL,
          "npgpe_lqr_optimal_gain");
    char *list = strdup(sizes);
    for (size_t mi = 0; mi < sizeof t1_methods / sizeof t1_methods[0]; ++mi) {
        const t1_method *m = &t1_methods[mi];
        if (only && !strstr(only, m->key))
            continue;
        strcpy(list, sizes);
        for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
            const size_t n = (size_t)strtoul(tok, NULL, 10);
            size_t steps = 0;
            const double t0 = bench_now();
            for (size_t run = 0; run < runs; ++run)
                steps += t1_run(m, n, lqr, mode, theta_star, 0x5eed0000u + 1000u * mi + run, 1000);
            const double t = bench_now() - t0;
            printf("table1\t%s\t%zu\t%zu\t%zu\t%zu\t%.6f\n", m->key, n, runs, steps,
                   steps * m->per_estimate * n, t);
            fflush(stdout);
        }
    }
    free(list);
    npgpe_lqr_destroy(lqr);
    return 0;
}

/* Where the time of one Table I iteration goes in the C loop of
 * --host-batch: per sample, the batch ask, the vectorized rollout, the batch
 * tell and the step's share, N-PGPE(b_H*) at N per estimate (batch 2N). */
static int section_table1_profile(size_t n)
{
    enum { CHUNK = 4096, ITERS = 40 };
    static double thetas[CHUNK], rets[CHUNK];
    static uint64_t ids[CHUNK];
    const double mu0 = -0.1, sigma = 0.01;
    const size_t batch = 2 * n;
    npgpe *h = NULL;
    check(npgpe_create(&h, NPGPE_NEWTON, 1, &mu0, &sigma, batch, 99), NULL, "npgpe_create");
    double t_ask = 0, t_roll = 0, t_tell = 0, t_step = 0;
    for (int it = 0; it < ITERS; ++it) {
        for (size_t done = 0; done < batch;) {
            const size_t k = batch - done < CHUNK ? batch - done : CHUNK;
            double t0 = bench_now();
            check(npgpe_sample_batch(h, k, thetas, ids), h, "npgpe_sample_batch");
            double t1 = bench_now();
            scalar_lqr_block(thetas, k, rets);
            double t2 = bench_now();
            check(npgpe_report_batch(h, k, ids, rets), h, "npgpe_report_batch");
            double t3 = bench_now();
            t_ask += t1 - t0;
            t_roll += t2 - t1;
            t_tell += t3 - t2;
            done += k;
        }
        const double t0 = bench_now();
        check(npgpe_step(h), h, "npgpe_step");
        t_step += bench_now() - t0;
    }
    const double per = 1e9 / (double)(ITERS * batch);
    printf("profile\t%zu\t%.2f\t%.2f\t%.2f\t%.2f\n", n, per * t_ask, per * t_roll, per * t_tell,
           per * t_step);
    npgpe_destroy(h);
    return 0;
}

/* ---- main ---------------------------------------------------------------------- */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: bench_optimizer [--quick] [--dim D] [--method pgpe|natural|newton]\n"
            "                       [ops] [large] [amortized] [rss] [models]\n"
            "       bench_optimizer table1 RUNS N1,N2,... [METHOD,...] [--host-lqr | --host-batch]\n"
            "       bench_optimizer table1-profile N\n"
            "Prints Markdown table rows | measure | libnpgpe | floor | ratio | target |\n"
            "(all five sections when none is named); table1 prints tab-separated\n"
            "lines for tests/bench/python_alternative.py. Methods: npgpe_bh npgpe_0\n"
            "natural_3 npgpe_bh_antithetic pgpe_2e-4. Returns from npgpe_lqr_return, or\n"
            "with --host-lqr from a plain C loop per sample, or with --host-batch from\n"
            "batch calls and that loop vectorized over the batch. See tests/bench/RESULTS.md.\n");
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--rss-child") == 0)
        return rss_child((size_t)strtoull(argv[2], NULL, 10), (size_t)strtoull(argv[3], NULL, 10));
    int ops = 0, large = 0, amort = 0, rss = 0, models = 0, any = 0;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--quick") == 0)
            quick = 1;
        else if (strcmp(argv[i], "--dim") == 0 && i + 1 < argc)
            only_dim = (size_t)strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--method") == 0 && i + 1 < argc) {
            ++i;
            only_method = strcmp(argv[i], "pgpe") == 0      ? NPGPE_PGPE
                          : strcmp(argv[i], "natural") == 0 ? NPGPE_NATURAL
                          : strcmp(argv[i], "newton") == 0  ? NPGPE_NEWTON
                                                            : -2;
            if (only_method == -2) {
                usage(stderr);
                return 2;
            }
        } else if (strcmp(argv[i], "ops") == 0)
            ops = any = 1;
        else if (strcmp(argv[i], "large") == 0)
            large = any = 1;
        else if (strcmp(argv[i], "amortized") == 0)
            amort = any = 1;
        else if (strcmp(argv[i], "rss") == 0)
            rss = any = 1;
        else if (strcmp(argv[i], "models") == 0)
            models = any = 1;
        else if (strcmp(argv[i], "table1-profile") == 0 && i + 1 < argc)
            return section_table1_profile((size_t)strtoull(argv[i + 1], NULL, 10));
        else if (strcmp(argv[i], "table1") == 0 && i + 2 < argc) {
            const char *last = argv[argc - 1];
            const t1_returns mode = strcmp(last, "--host-lqr") == 0     ? T1_HOST
                                    : strcmp(last, "--host-batch") == 0 ? T1_BATCH
                                                                        : T1_LIBRARY;
            const char *only = i + 3 < argc && strncmp(argv[i + 3], "--", 2) != 0 ? argv[i + 3] : NULL;
            return section_table1((size_t)strtoull(argv[i + 1], NULL, 10), argv[i + 2], only, mode);
        } else if (strcmp(argv[i], "--help") == 0) {
            usage(stdout);
            return 0;
        } else {
            usage(stderr);
            return 2;
        }
    }
    if (!any)
        ops = large = amort = rss = models = 1;
    if (ops)
        section_ops();
    if (large)
        section_large();
    if (amort)
        section_amortized();
    if (rss)
        section_rss();
    if (models)
        section_models();
    return 0;
}
