/*
 * The ask/tell loop of libnpgpe on the scalar LQR of the paper (Section V-A):
 * x' = x + u, u = theta x, r = -x^2 - u^2, x0 = 10, 30 steps, gamma = 0.95.
 * The environment is written here, as a host would write its own. libnpgpe
 * maximizes: the return is the (negative) LQR cost.
 *
 * The run stops on libnpgpe's criteria (a budget of 200 iterations' worth of
 * episodes, a step below xtol) or on the host's own (|mu - theta*| < 0.01),
 * searching theta in the box [-1, 0]; then the same problem runs again
 * through npgpe_optimize, which must walk the same trajectory.
 *
 *   lqr_ask_tell [N [seed]]     N samples per estimate (default 1000)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <npgpe.h>

static double episode_return(double theta)
{
    const double gamma = 0.95;
    double x = 10.0, discount = 1.0, ret = 0.0;
    for (int t = 0; t < 30; ++t) {
        const double u = theta * x;
        ret += discount * (-x * x - u * u);
        x += u;
        discount *= gamma;
    }
    return ret;
}

/* The maximizer of the closed form J(theta) = -x0^2 (1 + theta^2) sum_t (gamma (1+theta)^2)^t,
 * found by golden-section search on [-1, 0], where J is unimodal. */
static double optimal_gain(void)
{
    const double phi = (sqrt(5.0) - 1.0) / 2.0;
    double a = -1.0, b = 0.0;
    while (b - a > 1e-12) {
        const double c = b - phi * (b - a), d = a + phi * (b - a);
        if (episode_return(c) > episode_return(d))
            b = d;
        else
            a = c;
    }
    return 0.5 * (a + b);
}

static double objective(const double *theta, void *user)
{
    (void)user;
    return episode_return(theta[0]);
}

/* The same handle settings for both runs. */
static npgpe *make(size_t n, uint64_t seed)
{
    const double mean0 = -0.1, sigma = 0.01, lower = -1.0, upper = 0.0;
    npgpe *h = NULL;
    /* Double sampling: N samples for the gradient and N for the Hessian. */
    if (npgpe_create(&h, NPGPE_NEWTON, 1, &mean0, &sigma, 2 * n, seed) != NPGPE_OK) {
        char why[256];
        npgpe_validate_create(NPGPE_NEWTON, 1, &mean0, &sigma, 2 * n, seed, why, sizeof why);
        fprintf(stderr, "npgpe_create refused: %s\n", why);
        return NULL;
    }
    if (npgpe_set_bounds(h, &lower, &upper) != NPGPE_OK ||
        npgpe_set_max_evaluations(h, 200 * 2 * (uint64_t)n) != NPGPE_OK ||
        npgpe_set_xtol(h, 1e-3) != NPGPE_OK) {
        fprintf(stderr, "settings: %s\n", npgpe_last_error(h));
        npgpe_destroy(h);
        return NULL;
    }
    return h;
}

static int check(npgpe *h, npgpe_status s, const char *what)
{
    if (s != NPGPE_OK)
        fprintf(stderr, "%s: %s: %s\n", what, npgpe_status_string(s), npgpe_last_error(h));
    return s != NPGPE_OK;
}

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 1000;
    const uint64_t seed = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
    const double theta_star = optimal_gain();
    npgpe *h = make(n, seed);
    if (!h)
        return 1;
    printf("N-PGPE (optimal baselines) on the scalar LQR, N = %zu per estimate, seed %llu\n", n,
           (unsigned long long)seed);
    printf("optimum theta* = %.6f (gamma = 0.95)\n", theta_star);
    printf("%4s %12s %14s %12s %9s\n", "iter", "mu", "J(mu)", "|mu-theta*|", "modified");

    /* One loop serves every phase: ask while the phase wants samples, else step;
     * npgpe_should_stop is valid between asks as well as between steps. */
    double mu = -0.1;
    npgpe_stop_reason why;
    while ((why = npgpe_should_stop(h)) == NPGPE_STOP_NONE && fabs(mu - theta_star) >= 0.01) {
        if (npgpe_asks_left(h) > 0) {
            double theta;
            uint64_t id;
            if (check(h, npgpe_sample(h, &theta, &id), "sample") ||
                check(h, npgpe_report_return(h, id, episode_return(theta)), "report_return"))
                goto fail;
            continue;
        }
        const size_t before = npgpe_iteration(h);
        if (check(h, npgpe_step(h), "step"))
            goto fail;
        if (npgpe_iteration(h) == before)
            continue; /* a line-search or trust-region phase, not an iteration */
        int modified = 0;
        npgpe_get_mean(h, &mu);
        npgpe_get_hessian_modified(h, &modified);
        printf("%4zu %12.6f %14.4f %12.6f %9s\n", npgpe_iteration(h), mu, episode_return(mu),
               fabs(mu - theta_star), modified ? "yes" : "no");
    }
    double best_theta, best_return;
    npgpe_get_best(h, &best_theta, &best_return);
    printf("final mu = %.6f, optimum %.6f, error %.2e after %zu iterations (%llu episodes); "
           "stopped by %s\n", mu, theta_star, fabs(mu - theta_star), npgpe_iteration(h),
           (unsigned long long)npgpe_evaluations(h),
           why == NPGPE_STOP_NONE ? "the host (|mu - theta*| < 0.01)" : npgpe_stop_reason_string(why));
    printf("best sample theta = %.6f, J = %.4f\n", best_theta, best_return);
    const size_t iterations = npgpe_iteration(h);
    npgpe_destroy(h);

    /* The whole loop in one call, stopped after as many iterations' worth of
     * episodes: the same seed walks the same trajectory. */
    npgpe *g = make(n, seed);
    if (!g)
        return 1;
    npgpe_set_max_evaluations(g, (uint64_t)iterations * 2 * n);
    if (check(g, npgpe_optimize(g, objective, NULL, &why), "optimize")) {
        npgpe_destroy(g);
        return 1;
    }
    double mu_g;
    npgpe_get_mean(g, &mu_g);
    printf("npgpe_optimize: mu = %.6f after %zu iterations, stopped by %s%s\n", mu_g,
           npgpe_iteration(g), npgpe_stop_reason_string(why),
           mu_g == mu ? " (the same trajectory)" : " (A DIFFERENT TRAJECTORY)");
    npgpe_destroy(g);
    return fabs(mu - theta_star) < 0.01 && mu_g == mu ? 0 : 2;
fail:
    npgpe_destroy(h);
    return 1;
}
