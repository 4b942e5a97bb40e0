/*
 * The scalar LQR experiments of Section V-A (Table I and Figure 2) on the
 * library's LQR model: x' = A x + B u, u = theta x, r = -Q x^2 - R u^2,
 * x0 = 10, T = 30 steps, gamma = 0.95, one episode per policy, search
 * distribution N(mu, 0.01^2) from mu0 = -0.1.
 */
#ifndef PAPER_LQR_EXPERIMENT_H
#define PAPER_LQR_EXPERIMENT_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

#include <npgpe.h>

#include "paper_common.h"

#define PAPER_LQR_X0 10.0
#define PAPER_LQR_HORIZON 30
#define PAPER_LQR_GAMMA 0.95
#define PAPER_LQR_SIGMA 0.01
#define PAPER_LQR_MU0 (-0.1)
#define PAPER_LQR_TOLERANCE 0.01 /* converged when |mu - theta*| < this */
#define PAPER_LQR_DIVERGED 1e3   /* a run whose |mu| exceeds this has diverged */

/*
 * PGPE's step size, tuned once on the default domain with
 * `npgpe-table1 --tune-pgpe` (the Table I protocol at N = 1000, 20 runs per
 * value on the grid 1e-5 .. 1e-3, seeds apart from the table's) and then used
 * unchanged everywhere.
 */
#define PAPER_PGPE_ALPHA_TUNED 2e-4
#define PAPER_PGPE_ALPHA_TUNED_TEXT "2e-4"

/* Runs per cell of Table I and per method and domain of Figure 2: 20, 50,
 * and the paper's 100 in the full setting. */
size_t paper_lqr_runs_of(paper_setting s);

/* One domain of the scalar LQR. */
typedef struct {
    const char *name; /* short label for CSV files and plots */
    const char *text; /* for captions */
    double A, B, Q, R;
} paper_lqr_domain;

extern const paper_lqr_domain paper_lqr_default_domain;

/* One optimizer configuration. */
typedef struct {
    const char *label;   /* for tables and plots */
    const char *key;     /* for CSV files */
    npgpe_method method;
    int hessian_baseline_none; /* N-PGPE(0) */
    int antithetic;
    double alpha;                /* PGPE and natural only */
    unsigned batch_per_estimate; /* returns per step = this * N per estimate */
    int paper_rule; /* Newton: the paper's modified Newton step and same-sample baselines */
} paper_lqr_method;

typedef enum { PAPER_RUN_CONVERGED = 0, PAPER_RUN_CAPPED = 1, PAPER_RUN_DIVERGED = 2 } paper_run_outcome;

typedef struct {
    paper_run_outcome outcome;
    size_t iterations; /* steps taken (to convergence when converged) */
    size_t modified;   /* Newton steps whose Hessian estimate was modified */
    double final_mean;
} paper_run_result;

/* Creates the domain's model; prints the library's message on failure. */
npgpe_status paper_lqr_create(const paper_lqr_domain *d, npgpe_lqr **out);

/* What Table I and Figure 2 share: their runs in parallel, each with its
 * derived seed, on models of their own thread. */
typedef struct {
    uint64_t seed;             /* the master seed (--seed) */
    size_t runs;               /* per cell */
    npgpe_lqr **lqr;           /* [thread * n_domains + domain]: a handle serves one thread */
    paper_run_result *results; /* one per run, in task order */
    uint64_t *seeds;           /* the seed of each run */
    pthread_mutex_t lock;      /* for the program's progress counters */
    paper_progress progress;
} paper_lqr_experiment;

/* x zeroed and its lock made; the seed and the setting's runs from cli. */
void paper_lqr_experiment_init(paper_lqr_experiment *x, const paper_cli *cli);
/* The models, one per thread and domain. Returns 0, or -1 (message printed). */
int paper_lqr_experiment_models(paper_lqr_experiment *x, const paper_lqr_domain *domains,
                                size_t n_domains, unsigned threads);
/* Runs fn(ctx, task, thread) for the n tasks on `threads` threads (monitor
 * on ctx shows the progress), after making n zeroed results and seeds for the
 * tasks to fill (any before are freed); then closes the progress line and,
 * times non-NULL, writes "wall time W (CPU time C)" of the loop there.
 * Returns 0, or non-zero on failure (message printed). */
int paper_lqr_experiment_run(paper_lqr_experiment *x, size_t n, unsigned threads,
                             paper_task_fn fn, paper_monitor_fn monitor, void *ctx, char *times,
                             size_t times_len);
/* Destroys the models and frees the runs. */
void paper_lqr_experiment_free(paper_lqr_experiment *x, size_t n_domains, unsigned threads);

/* The optimal gain theta* of the domain (finite horizon, exact). */
npgpe_status paper_lqr_optimum(const paper_lqr_domain *d, double *theta_star);

/*
 * One run: `batch` returns per step, at most `cap` steps; with
 * stop_at_convergence the run ends at the first mean within the tolerance of
 * theta_star, otherwise it goes on to `cap` (a diverged run stops early).
 * trace (cap + 1 doubles, may be NULL) receives mu after each step, mu0 first,
 * NAN after a divergence. Returns 0, or -1 when the library refused a call
 * (message printed).
 */
int paper_lqr_run(const paper_lqr_method *m, size_t batch, const npgpe_lqr *lqr, double theta_star,
                  uint64_t seed, size_t cap, int stop_at_convergence, paper_run_result *result,
                  double *trace);

/*
 * The same update rule with exact derivatives of J (central differences of
 * the closed form): the N -> infinity limit of the method, or -1 iterations
 * when it does not converge within cap. Newton: mu -= J'/J'' while J'' < 0.
 */
long paper_lqr_exact_iterations(const paper_lqr_method *m, const npgpe_lqr *lqr,
                                double theta_star, size_t cap);

#endif /* PAPER_LQR_EXPERIMENT_H */
