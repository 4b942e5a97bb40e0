/* The default quadrotor task against the paper's Table II: the return of the
 * paper's rho0 on both distances, and the slope at rho0 seen by one step of
 * the paper's PGPE. The paper's numbers are copied here with their source
 * (Section V-B, Table II and its caption). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include "npgpe.h"

#define DIM 6
#define BATCH 200 /* flights of the one-step check */
static const double rho0[DIM] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};

typedef struct {
    npgpe_distance d;
    double paper_rho0;  /* Table II caption: R(rho0) */
    double paper_pgpe;  /* Table II: R after the paper's whole PGPE run */
    double paper_alpha; /* Section V-B: the paper's PGPE step size on this distance */
} paper_row;

static const paper_row rows[2] = {
    {NPGPE_DISTANCE_L1, -225.6, -187.0, 1e-4},
    {NPGPE_DISTANCE_L2_SQUARED, -14.45, -13.58, 1e-2},
};

static double fly(npgpe_quadrotor *q, const double *g)
{
    double r = 0.0;
    assert_int_equal(npgpe_quadrotor_return(q, g, &r), NPGPE_OK);
    npgpe_flight_outcome out;
    assert_int_equal(npgpe_quadrotor_last_flight(q, &out, NULL), NPGPE_OK);
    assert_int_equal(out, NPGPE_FLIGHT_COMPLETED);
    return r;
}

/* R(rho0) of the default task within 5 % of the paper's, on both distances. */
static void default_task_scores_the_papers_rho0_return(void **state)
{
    (void)state;
    for (int k = 0; k < 2; ++k) {
        npgpe_quadrotor *q = NULL;
        assert_int_equal(npgpe_quadrotor_create(&q, rows[k].d), NPGPE_OK);
        const double r = fly(q, rho0);
        print_message("distance %d: R(rho0) = %.4g, paper %.4g (%+.1f %%)\n", (int)rows[k].d, r,
                      rows[k].paper_rho0, 100.0 * (r / rows[k].paper_rho0 - 1.0));
        assert_true(fabs(r - rows[k].paper_rho0) <= 0.05 * fabs(rows[k].paper_rho0));
        npgpe_quadrotor_destroy(q);
    }
}

/*
 * One step of the paper's PGPE (its alpha, 200 flights, Sigma = 0.01^2 I,
 * optimal baseline) from rho0 gains less than the paper's whole PGPE run:
 * rho0 is not on a slope steep enough to make the paper's step sizes
 * meaningless. The step's gain varies with the sample; its standard
 * deviation is estimated from the same 200 flights (first order: gain =
 * grad R . alpha g_hat, g_hat the mean of 200 per-flight terms
 * (R_i - b) (theta_i - mu) / sigma^2), and the observed gain plus three of
 * them must stay below the paper's. The step itself is recomputed here from
 * the flights and must match the library's mean.
 */
static void one_pgpe_step_gains_less_than_the_papers_whole_run(void **state)
{
    (void)state;
    const double sigma_v = 0.01;
    double sigma[DIM];
    for (int i = 0; i < DIM; ++i)
        sigma[i] = sigma_v;
    double *theta = malloc(BATCH * DIM * sizeof *theta), *ret = malloc(BATCH * sizeof *ret);
    uint64_t *ids = malloc(BATCH * sizeof *ids);
    assert_non_null(theta);
    assert_non_null(ret);
    assert_non_null(ids);
    for (int k = 0; k < 2; ++k) {
        npgpe_quadrotor *q = NULL;
        assert_int_equal(npgpe_quadrotor_create(&q, rows[k].d), NPGPE_OK);
        const double r0 = fly(q, rho0);
        npgpe *h = NULL;
        assert_int_equal(npgpe_create(&h, NPGPE_PGPE, DIM, rho0, sigma, BATCH, 1507u + (uint64_t)k),
                         NPGPE_OK);
        assert_int_equal(npgpe_set_step_size(h, rows[k].paper_alpha), NPGPE_OK);
        assert_int_equal(npgpe_set_max_pending(h, BATCH), NPGPE_OK);
        assert_int_equal(npgpe_sample_batch(h, BATCH, theta, ids), NPGPE_OK);
        for (int j = 0; j < BATCH; ++j)
            ret[j] = fly(q, &theta[j * DIM]);
        assert_int_equal(npgpe_report_batch(h, BATCH, ids, ret), NPGPE_OK);
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        double mu1[DIM];
        assert_int_equal(npgpe_get_mean(h, mu1), NPGPE_OK);
        npgpe_destroy(h);

        /* The estimate from the flights: optimal baseline b = sum R |g|^2 / sum |g|^2. */
        double num = 0.0, den = 0.0;
        for (int j = 0; j < BATCH; ++j) {
            double g2 = 0.0;
            for (int i = 0; i < DIM; ++i) {
                const double g = (theta[j * DIM + i] - rho0[i]) / (sigma_v * sigma_v);
                g2 += g * g;
            }
            num += ret[j] * g2;
            den += g2;
        }
        const double b = num / den;
        double terms[BATCH][DIM], ghat[DIM] = {0};
        for (int j = 0; j < BATCH; ++j)
            for (int i = 0; i < DIM; ++i) {
                terms[j][i] = (ret[j] - b) * (theta[j * DIM + i] - rho0[i]) / (sigma_v * sigma_v);
                ghat[i] += terms[j][i] / BATCH;
            }
        for (int i = 0; i < DIM; ++i)
            assert_true(fabs(mu1[i] - (rho0[i] + rows[k].paper_alpha * ghat[i])) <=
                        1e-9 * (1.0 + fabs(rho0[i])));
        /* Var(grad . g_hat) ~ g_hat' S g_hat / N, S the covariance of the terms. */
        double var = 0.0;
        for (int j = 0; j < BATCH; ++j) {
            double proj = 0.0;
            for (int i = 0; i < DIM; ++i)
                proj += (terms[j][i] - ghat[i]) * ghat[i];
            var += proj * proj / (BATCH - 1);
        }
        const double sd_gain = rows[k].paper_alpha * sqrt(var / BATCH) / fabs(r0);

        const double gain = (fly(q, mu1) - r0) / fabs(r0);
        const double paper_gain = (rows[k].paper_pgpe - rows[k].paper_rho0) / fabs(rows[k].paper_rho0);
        print_message("distance %d: one step gains %+.2f %% (sd %.2f %%), the paper's whole PGPE "
                      "run %+.1f %%\n", (int)rows[k].d, 100.0 * gain, 100.0 * sd_gain,
                      100.0 * paper_gain);
        assert_true(gain + 3.0 * sd_gain < paper_gain);
        npgpe_quadrotor_destroy(q);
    }
    free(theta);
    free(ret);
    free(ids);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(default_task_scores_the_papers_rho0_return),
    cmocka_unit_test(one_pgpe_step_gains_less_than_the_papers_whole_run),
)
