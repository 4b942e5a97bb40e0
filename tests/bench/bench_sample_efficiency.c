/*
 * Episodes to reach a target, for the paper's N-PGPE and each option libnpgpe
 * adds (regression estimator, line search, trust region, sigma adaptation,
 * sigma shaped by the Hessian)
 * and their combination, on the scalar LQR of the paper, a 2x2 LQR with a
 * full gain, and the quadrotor, each deterministic and with additive
 * Gaussian noise on the returns (see main for the sizes and sigma0). Prints
 * tab-separated rows
 *   problem  method  median  q1  q3  converged/seeds
 * which tests/bench/sample_efficiency.sh merges with CMA-ES's.
 *
 *   bench_sample_efficiency [--seeds N] [--problems lqr1,lqr2,quad] [--only TEXT]
 *                           [--noisy both|no|only] [--quad-target R] [--quad-budget E]
 * --only runs the methods whose name contains TEXT.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <npgpe.h>

#define MAX_DIM 6

typedef struct problem problem;
struct problem {
    const char *name;
    size_t dim;
    double mu0[MAX_DIM], sigma0;
    double noise;              /* sd of additive Gaussian noise on returns (0: deterministic) */
    size_t budget;             /* episodes before a run counts as not converged */
    size_t paper_batch;        /* returns per step of the paper's N-PGPE (2N under double sampling) */
    double (*value)(problem *p, const double *theta); /* noise-free return */
    int (*reached)(problem *p, const double *mu);
    double theta_star[MAX_DIM], target;
    npgpe_lqr *lqr;
    npgpe_quadrotor *quad;
    gsl_rng *noise_rng;
};

static double lqr_value(problem *p, const double *theta)
{
    double r;
    npgpe_lqr_return(p->lqr, theta, &r);
    return r;
}

static int lqr_reached(problem *p, const double *mu)
{
    for (size_t i = 0; i < p->dim; ++i)
        if (!(fabs(mu[i] - p->theta_star[i]) < 0.01))
            return 0;
    return 1;
}

static double quad_value(problem *p, const double *theta)
{
    double r;
    npgpe_quadrotor_return(p->quad, theta, &r);
    return r;
}

static int quad_reached(problem *p, const double *mu) { return quad_value(p, mu) >= p->target; }

typedef struct {
    const char *name;
    npgpe_estimator estimator;
    npgpe_step_control step_control;
    int antithetic, sigma_adaptation;
    size_t evaluations; /* per candidate mean */
    int regression_batch; /* the fit's smallest full-rank batch instead of the paper's */
    int sigma_shape;
} config;

static const config configs[] = {
    {"paper N-PGPE(b_H*)", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 0, 0, 1, 0, 0},
    {"regression", NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_UNIT, 0, 0, 1, 1, 0},
    {"line search", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_LINE_SEARCH, 0, 0, 1, 0, 0},
    {"trust region", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_TRUST_REGION, 0, 0, 1, 0, 0},
    {"sigma adaptation", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 0, 1, 1, 0, 0},
    {"sigma adaptation+shape", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 0, 1, 1, 0, 1},
    {"antithetic", NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 0, 1, 0, 0},
    {"regression+antithetic+line search+sigma", NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_LINE_SEARCH, 1, 1, 1, 1, 0},
    {"regression+antithetic+line search+sigma+shape", NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_LINE_SEARCH, 1, 1, 1, 1,
     1},
    {"regression+antithetic+trust region(4)", NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_TRUST_REGION, 1, 0, 4, 1, 0},
    {"regression+antithetic+trust region(4)+sigma", NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_TRUST_REGION, 1, 1, 4, 1, 0},
};
#define NCONFIGS (sizeof configs / sizeof configs[0])

/* Episodes (returns told) until the mean reaches the target, or 0 if the
 * budget ran out first. */
static size_t run(problem *p, const config *c, uint64_t seed)
{
    /* The fewest samples that determine the quadratic fit: p = (d+1)(d+2)/2,
     * or with mirrored pairs (whose even part repeats) one pair per even
     * coefficient, 2 (1 + d(d+1)/2). */
    const size_t d = p->dim, pcoef = (d + 1) * (d + 2) / 2, even = 1 + d * (d + 1) / 2;
    const size_t batch = !c->regression_batch ? p->paper_batch : c->antithetic ? 2 * even : pcoef;
    double sigma[MAX_DIM], theta[MAX_DIM], mu[MAX_DIM];
    for (size_t i = 0; i < d; ++i)
        sigma[i] = p->sigma0;
    npgpe *h = NULL;
    if (npgpe_create(&h, NPGPE_NEWTON, d, p->mu0, sigma, batch, seed) != NPGPE_OK)
        return 0;
    npgpe_set_antithetic(h, c->antithetic);
    npgpe_set_estimator(h, c->estimator);
    npgpe_set_step_control(h, c->step_control);
    npgpe_set_candidate_evaluations(h, c->evaluations);
    npgpe_set_sigma_adaptation(h, c->sigma_adaptation);
    npgpe_set_sigma_shape(h, c->sigma_shape);
    gsl_rng_set(p->noise_rng, seed * 7919 + 17);
    size_t episodes = 0, done = 0;
    size_t iteration = 0;
    while (episodes < p->budget) {
        while (npgpe_asks_left(h) > 0) {
            uint64_t id;
            npgpe_sample(h, theta, &id);
            double r = p->value(p, theta);
            if (p->noise > 0)
                r += gsl_ran_gaussian_ziggurat(p->noise_rng, p->noise);
            npgpe_report_return(h, id, r);
            ++episodes;
        }
        if (npgpe_step(h) != NPGPE_OK)
            npgpe_discard_batch(h);
        if (npgpe_iteration(h) != iteration) {
            iteration = npgpe_iteration(h);
            npgpe_get_mean(h, mu);
            if (p->reached(p, mu)) {
                done = episodes;
                break;
            }
        }
    }
    npgpe_destroy(h);
    return done;
}

static int cmp_size(const void *a, const void *b)
{
    const size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* Quantile q of the sorted runs, counting runs that did not converge as +inf. */
static double quantile(const size_t *sorted, size_t n, double q)
{
    const double pos = q * (double)(n - 1);
    const size_t lo = (size_t)floor(pos), hi = (size_t)ceil(pos);
    const double a = sorted[lo] ? (double)sorted[lo] : INFINITY, b = sorted[hi] ? (double)sorted[hi] : INFINITY;
    return a == b ? a : a + (pos - (double)lo) * (b - a);
}

static void report(problem *p, const config *c, size_t seeds)
{
    size_t *e = calloc(seeds, sizeof *e), ok = 0;
    for (size_t s = 0; s < seeds; ++s) {
        e[s] = run(p, c, 1000 + s);
        ok += e[s] != 0;
    }
    for (size_t s = 0; s < seeds; ++s) /* not converged sorts last */
        if (!e[s])
            e[s] = (size_t)-1;
    qsort(e, seeds, sizeof *e, cmp_size);
    for (size_t s = 0; s < seeds; ++s)
        if (e[s] == (size_t)-1)
            e[s] = 0;
    printf("%s\t%s\t%.0f\t%.0f\t%.0f\t%zu/%zu\n", p->name, c->name, quantile(e, seeds, 0.5),
           quantile(e, seeds, 0.25), quantile(e, seeds, 0.75), ok, seeds);
    fflush(stdout);
    free(e);
}

int main(int argc, char **argv)
{
    size_t seeds = 30, quad_budget = 40000;
    const char *which = "lqr1,lqr2,quad";
    double quad_target = NAN;
    const char *only = NULL, *noisy_runs = "both";
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--seeds") && i + 1 < argc)
            seeds = strtoul(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--problems") && i + 1 < argc)
            which = argv[++i];
        else if (!strcmp(argv[i], "--quad-target") && i + 1 < argc)
            quad_target = strtod(argv[++i], NULL);
        else if (!strcmp(argv[i], "--noisy") && i + 1 < argc)
            noisy_runs = argv[++i];
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            only = argv[++i];
        else if (!strcmp(argv[i], "--quad-budget") && i + 1 < argc)
            quad_budget = strtoul(argv[++i], NULL, 10);
        else {
            fprintf(stderr, "usage: %s [--seeds N] [--problems lqr1,lqr2,quad] [--only TEXT] [--noisy both|no|only] [--quad-target R] [--quad-budget E]\n", argv[0]);
            return 2;
        }
    }
    gsl_rng *noise = gsl_rng_alloc(gsl_rng_mt19937);

    /* The paper's scalar LQR: gamma = 0.95 (rho* = -0.6037), x0 = 10, T = 30. */
    const double one = 1.0, x0 = 10.0;
    problem lqr1 = {.name = "LQR 1x1", .dim = 1, .mu0 = {-0.1}, .sigma0 = 0.01, .budget = 200000,
                    .paper_batch = 200, .value = lqr_value, .reached = lqr_reached, .noise_rng = noise};
    npgpe_lqr_create(&lqr1.lqr, 1, 1, &one, &one, &one, &one, &x0, 0.95, 30);
    npgpe_lqr_optimal_gain(lqr1.lqr, lqr1.theta_star);

    /* A coupled, slightly unstable 2x2 system with a full 2x2 gain (d = 4). */
    const double A[4] = {1.0, 0.2, -0.1, 0.9}, B[4] = {1.0, 0.0, 0.3, 1.0}, Q[4] = {1, 0, 0, 1},
                 R[4] = {1, 0, 0, 1}, x02[2] = {10.0, -5.0};
    problem lqr2 = {.name = "LQR 2x2", .dim = 4, .mu0 = {-0.1, 0, 0, -0.1}, .sigma0 = 0.01, .budget = 400000,
                    .paper_batch = 200, .value = lqr_value, .reached = lqr_reached, .noise_rng = noise};
    npgpe_lqr_create(&lqr2.lqr, 2, 2, A, B, Q, R, x02, 0.95, 30);
    npgpe_lqr_optimal_gain(lqr2.lqr, lqr2.theta_star);

    problem quad = {.name = "quadrotor d1", .dim = 6, .mu0 = {1, -1, 80, 0.8, 0.8, 1.6}, .sigma0 = 0.01,
                    .budget = quad_budget, .paper_batch = 4000, .value = quad_value, .reached = quad_reached,
                    .target = quad_target, .noise_rng = noise};
    npgpe_quadrotor_create(&quad.quad, NPGPE_DISTANCE_L1);

    fprintf(stderr, "LQR 1x1 optimum %.6f; LQR 2x2 optimum [%.6f %.6f; %.6f %.6f]\n", lqr1.theta_star[0],
            lqr2.theta_star[0], lqr2.theta_star[1], lqr2.theta_star[2], lqr2.theta_star[3]);
    problem *all[] = {&lqr1, &lqr2, &quad};
    const char *keys[] = {"lqr1", "lqr2", "quad"};
    for (int pi = 0; pi < 3; ++pi) {
        if (!strstr(which, keys[pi]) || (pi == 2 && isnan(quad_target)))
            continue;
        problem *p = all[pi];
        for (int noisy = 0; noisy <= 1; ++noisy) {
            if ((noisy && !strcmp(noisy_runs, "no")) || (!noisy && !strcmp(noisy_runs, "only")))
                continue;
            /* Noise: sd 1.0 on the LQRs (|J*| ~ 160), 1 % of |R(rho0)| on the
             * quadrotor; with it every method explores with sigma0 = 0.05,
             * since at 0.01 the curvature signal (~ J'' sigma^2) is far below it. */
            problem q = *p;
            q.noise = noisy ? (pi == 2 ? 0.01 * fabs(quad_value(p, p->mu0)) : 1.0) : 0.0;
            q.sigma0 = noisy ? 0.05 : p->sigma0;
            char name[64];
            snprintf(name, sizeof name, "%s%s", p->name, noisy ? " noisy" : "");
            q.name = name;
            for (size_t c = 0; c < NCONFIGS; ++c) {
                if (pi == 2 && c == 0)
                    continue; /* the paper's setting defines the quadrotor target */
                if (only && !strstr(configs[c].name, only))
                    continue;
                report(&q, &configs[c], seeds);
            }
        }
    }
    npgpe_lqr_destroy(lqr1.lqr);
    npgpe_lqr_destroy(lqr2.lqr);
    npgpe_quadrotor_destroy(quad.quad);
    gsl_rng_free(noise);
    return 0;
}
