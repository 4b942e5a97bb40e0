/*
 * A user's program, built out of tree against an installed libnpgpe with
 * nothing but pkg-config (tests/install/install_test.py). It checks that the
 * installed header and the library the loader picks agree on the version,
 * then runs Newton PGPE (mirrored pairs, 500 per estimate) on
 * J(theta) = -1/2 (theta - t)^T M (theta - t) and exits 0 when mu lands on t.
 */
#include <stdio.h>

#include <npgpe.h>

#define DIM 2

static double objective(const double *theta)
{
    static const double t[DIM] = {1.5, -0.5};
    static const double M[DIM][DIM] = {{2.0, 0.5}, {0.5, 1.0}};
    double e[DIM], J = 0.0;
    for (int i = 0; i < DIM; ++i)
        e[i] = theta[i] - t[i];
    for (int i = 0; i < DIM; ++i)
        for (int j = 0; j < DIM; ++j)
            J -= 0.5 * e[i] * M[i][j] * e[j];
    return J;
}

int main(void)
{
    int major, minor, patch;
    npgpe_version(&major, &minor, &patch);
    printf("header %d.%d.%d, library %s\n", NPGPE_VERSION_MAJOR, NPGPE_VERSION_MINOR,
           NPGPE_VERSION_PATCH, npgpe_version_string());
    if (major != NPGPE_VERSION_MAJOR || minor != NPGPE_VERSION_MINOR ||
        patch != NPGPE_VERSION_PATCH) {
        fprintf(stderr, "header/library version mismatch\n");
        return 3;
    }

    const double mean0[DIM] = {0.0, 0.0}, sigma[DIM] = {0.5, 0.5};
    npgpe *h = NULL;
    npgpe_status s = npgpe_create(&h, NPGPE_NEWTON, DIM, mean0, sigma, 2000, 7);
    if (s == NPGPE_OK)
        s = npgpe_set_antithetic(h, 1);
    if (s != NPGPE_OK) {
        fprintf(stderr, "set-up: %s\n", npgpe_status_string(s));
        npgpe_destroy(h);
        return 1;
    }
    double theta[DIM], mu[DIM];
    for (int it = 0; it < 6 && s == NPGPE_OK; ++it) {
        for (size_t k = 0; k < npgpe_batch_size(h) && s == NPGPE_OK; ++k) {
            uint64_t id;
            s = npgpe_sample(h, theta, &id);
            if (s == NPGPE_OK)
                s = npgpe_report_return(h, id, objective(theta));
        }
        if (s == NPGPE_OK)
            s = npgpe_step(h);
    }
    if (s != NPGPE_OK) {
        fprintf(stderr, "%s: %s\n", npgpe_status_string(s), npgpe_last_error(h));
        npgpe_destroy(h);
        return 1;
    }
    npgpe_get_mean(h, mu);
    npgpe_destroy(h);
    printf("mu = (%.4f, %.4f), optimum (1.5, -0.5)\n", mu[0], mu[1]);
    return (mu[0] - 1.5) * (mu[0] - 1.5) + (mu[1] + 0.5) * (mu[1] + 0.5) < 0.01 ? 0 : 2;
}
