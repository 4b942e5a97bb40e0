/*
 * The ask/tell loop of libnpgpe on the scalar LQR of the paper (Section V-A):
 * x' = x + u, u = theta x, r = -x^2 - u^2, x0 = 10, 30 steps, gamma = 0.95.
 * The environment is written here, as a host would write its own.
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
    const double mean0 = -0.1, sigma = 0.01, theta_star = optimal_gain();
    npgpe *h = NULL;

    /* Double sampling: N samples for the gradient and N for the Hessian. */
    if (npgpe_create(&h, NPGPE_NEWTON, 1, &mean0, &sigma, 2 * n, seed) != NPGPE_OK) {
        fprintf(stderr, "npgpe_create failed\n");
        return 1;
    }
    printf("N-PGPE (optimal baselines) on the scalar LQR, N = %zu per estimate, seed %llu\n", n,
           (unsigned long long)seed);
    printf("optimum theta* = %.6f (gamma = 0.95)\n", theta_star);
    printf("%4s %12s %14s %12s %9s\n", "iter", "mu", "J(mu)", "|mu-theta*|", "modified");

    double mu = mean0;
    for (size_t it = 0; it < 200 && fabs(mu - theta_star) >= 0.01; ++it) {
        for (size_t k = 0; k < npgpe_batch_size(h); ++k) {
            double theta;
            uint64_t id;
            if (check(h, npgpe_sample(h, &theta, &id), "sample") ||
                check(h, npgpe_report_return(h, id, episode_return(theta)), "report_return"))
                goto fail;
        }
        if (check(h, npgpe_step(h), "step"))
            goto fail;
        int modified = 0;
        npgpe_get_mean(h, &mu);
        npgpe_get_hessian_modified(h, &modified);
        printf("%4zu %12.6f %14.4f %12.6f %9s\n", npgpe_iteration(h), mu, episode_return(mu),
               fabs(mu - theta_star), modified ? "yes" : "no");
    }
    printf("final mu = %.6f, optimum %.6f, error %.2e after %zu iterations (%zu episodes)\n", mu,
           theta_star, fabs(mu - theta_star), npgpe_iteration(h), npgpe_iteration(h) * 2 * n);
    npgpe_destroy(h);
    return fabs(mu - theta_star) < 0.01 ? 0 : 2;
fail:
    npgpe_destroy(h);
    return 1;
}
