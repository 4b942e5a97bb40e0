/* Shared pieces of the core tests: objectives with known closed forms and
 * small statistics. */
#ifndef NPGPE_TEST_HELPERS_H
#define NPGPE_TEST_HELPERS_H

#include <stddef.h>
#include <stdint.h>

#include <gsl/gsl_rng.h>
#include <npgpe.h>

#define MAX_DIM 6

/* J(theta) = c - 1/2 (theta - theta*)^T M (theta - theta*), M SPD. Then
 * calJ(mu) = E J(mu + sigma z) has gradient -M (mu - theta*) and Hessian -M. */
typedef struct {
    size_t dim;
    double c;
    double theta_star[MAX_DIM];
    double M[MAX_DIM * MAX_DIM]; /* row-major */
} quadratic;

/* A fixed SPD M = L L^T + I/2 (L lower triangular from a simple formula),
 * theta*_i = 0.3 i - 0.5, c = 50. */
quadratic quadratic_make(size_t dim);
double quadratic_value(const quadratic *q, const double *theta);
void quadratic_gradient(const quadratic *q, const double *mu, double *g); /* -M (mu - theta*) */

/* q plus Gaussian noise of standard deviation sd on every return, from GSL's
 * mt19937 seeded with seed (ziggurat draws); noisy_free releases the
 * generator. noisy_objective is an objective (below) on it. */
typedef struct {
    const quadratic *q;
    gsl_rng *rng;
    double sd;
} noisy_quadratic;
noisy_quadratic noisy_make(const quadratic *q, unsigned long seed, double sd);
void noisy_free(const noisy_quadratic *n);
double noisy_objective(const void *ctx, const double *theta);

/* Scalar LQR of the paper: x' = x + u, u = theta x, r = -x^2 - u^2, x0 = 10, 30 steps. */
double lqr_return(double theta, double gamma);
/* A Newton PGPE handle on it from the paper's mu0 = LQR_MU0, sigma = 0.01
 * (asserting that create succeeds). */
#define LQR_MU0 (-0.1)
npgpe *lqr_newton_handle(size_t batch, uint64_t seed);

/* Asks the whole batch, tells every return of `f` in ask order, then steps.
 * Returns the step's status (asserting that ask and tell succeed). If thetas
 * and rets are not NULL they receive the batch (batch * dim and batch doubles). */
typedef double (*objective)(const void *ctx, const double *theta);
npgpe_status run_batch(npgpe *h, objective f, const void *ctx, double *thetas, double *rets);
double quadratic_objective(const void *ctx, const double *theta);

/* One pass of the loop every host writes: while asks are left, ask, evaluate
 * f, tell; then step. Returns the step's status; *told (if not NULL) grows by
 * the returns told. */
npgpe_status run_phase(npgpe *h, objective f, const void *ctx, size_t *told);
/* Runs phases, asserting that each step succeeds, until one more iteration
 * is complete (line search and trust region take several); returns the
 * returns told. */
size_t run_iteration(npgpe *h, objective f, const void *ctx);

/* The two handles' means are the same bits. */
void assert_same_mean(const npgpe *a, const npgpe *b);
/* Runs `iterations` batches of f on a and b in lockstep (run_batch) and
 * asserts that every batch draws the same bits on both, and that the means
 * end the same: the "same seed, same trajectory" check. */
void assert_same_run(npgpe *a, npgpe *b, objective f, const void *ctx, int iterations);

/* Running mean and variance (Welford). */
typedef struct {
    size_t n;
    double mean, m2;
} welford;
void welford_add(welford *w, double x);
double welford_variance(const welford *w);
double welford_standard_error(const welford *w);

#endif
