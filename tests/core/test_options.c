/* The option table behind npgpe_set_option / npgpe_get_option /
 * npgpe_option_info: every option reads back what its setter set, new
 * handles read the defaults npgpe.h documents, and the typed setters and
 * npgpe_set_option refuse the same values the same way. The expected values
 * are those the header states, written out here. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "helpers.h"

#define OPTIONS 17
#define D 2
#define BATCH 12 /* >= (D+1)(D+2)/2 = 6: the regression estimator is allowed */

static const char *const names[OPTIONS] = {
    "step_size", "gradient_baseline", "hessian_baseline", "double_sampling", "antithetic",
    "max_pending", "eigen_floor", "estimator", "step_control", "sigma_adaptation",
    "candidate_evaluations", "safeguard", "baseline_split", "sample_reuse", "adaptive_sampling",
    "step_work", "sigma_shape",
};

/* The defaults of npgpe.h for a handle of batch size BATCH (an option that
 * does not apply to a method reads its default there too). */
static double documented_default(npgpe_method m, int o)
{
    switch (o) {
    case NPGPE_OPTION_STEP_SIZE: return m == NPGPE_PGPE ? 1e-3 : 1.0;
    case NPGPE_OPTION_GRADIENT_BASELINE: return NPGPE_BASELINE_OPTIMAL;
    case NPGPE_OPTION_HESSIAN_BASELINE: return NPGPE_BASELINE_OPTIMAL;
    case NPGPE_OPTION_DOUBLE_SAMPLING: return 1;
    case NPGPE_OPTION_ANTITHETIC: return 0;
    case NPGPE_OPTION_MAX_PENDING: return BATCH; /* min(batch_size, 4096) */
    case NPGPE_OPTION_EIGEN_FLOOR: return 1e-6;
    case NPGPE_OPTION_ESTIMATOR: return NPGPE_ESTIMATOR_SCORE;
    case NPGPE_OPTION_STEP_CONTROL: return NPGPE_STEP_UNIT;
    case NPGPE_OPTION_SIGMA_ADAPTATION: return 0;
    case NPGPE_OPTION_CANDIDATE_EVALUATIONS: return 1;
    case NPGPE_OPTION_SAFEGUARD: return NPGPE_SAFEGUARD_NOISE;
    case NPGPE_OPTION_BASELINE_SPLIT: return 1;
    case NPGPE_OPTION_SAMPLE_REUSE: return 0;
    case NPGPE_OPTION_ADAPTIVE_SAMPLING: return 0;
    case NPGPE_OPTION_STEP_WORK: return 0;
    case NPGPE_OPTION_SIGMA_SHAPE: return 0;
    }
    return NAN;
}

static npgpe *make_with_batch(npgpe_method m, size_t batch)
{
    const double mu[D] = {0.5, -1.0}, sigma[D] = {0.2, 0.3};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, m, D, mu, sigma, batch, 7), NPGPE_OK);
    return h;
}

static npgpe *make(npgpe_method m) { return make_with_batch(m, BATCH); }

static double get(const npgpe *h, int o)
{
    double v = -12345.0;
    assert_int_equal(npgpe_get_option(h, (npgpe_option)o, &v), NPGPE_OK);
    return v;
}

static void test_new_handles_read_the_documented_defaults(void **state)
{
    (void)state;
    const npgpe_method methods[] = {NPGPE_PGPE, NPGPE_NATURAL, NPGPE_NEWTON};
    for (int k = 0; k < 3; ++k) {
        npgpe *h = make(methods[k]);
        for (int o = 0; o < OPTIONS; ++o) {
            double info_default = 0;
            int applies = -1;
            assert_int_equal(npgpe_option_info((npgpe_option)o, methods[k], NULL, NULL, NULL, &info_default,
                                               &applies), NPGPE_OK);
            const double want = documented_default(methods[k], o);
            if (get(h, o) != want)
                fail_msg("method %d option %s reads %g, npgpe.h says %g", (int)methods[k], names[o], get(h, o),
                         want);
            /* The handle-free default is the handle's, but for max_pending (4096 for large batches). */
            assert_true(info_default == (o == NPGPE_OPTION_MAX_PENDING ? 4096.0 : want));
        }
        npgpe_destroy(h);
    }
}

static void test_getters_return_what_the_typed_setters_set(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_NEWTON);
    assert_int_equal(npgpe_set_gradient_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
    assert_int_equal(npgpe_set_hessian_baseline(h, NPGPE_BASELINE_NONE), NPGPE_OK);
    assert_int_equal(npgpe_set_double_sampling(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, 7), NPGPE_OK); /* any nonzero int is on */
    assert_int_equal(npgpe_set_max_pending(h, 6), NPGPE_OK);
    assert_int_equal(npgpe_set_eigen_floor(h, 0.25), NPGPE_OK);
    assert_int_equal(npgpe_set_estimator(h, NPGPE_ESTIMATOR_REGRESSION), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_TRUST_REGION), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_adaptation(h, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_candidate_evaluations(h, 3), NPGPE_OK);
    assert_int_equal(npgpe_set_safeguard(h, NPGPE_SAFEGUARD_PAPER), NPGPE_OK);
    assert_int_equal(npgpe_set_baseline_split(h, 0), NPGPE_OK);
    assert_int_equal(npgpe_set_sample_reuse(h, 40), NPGPE_OK);
    assert_int_equal(npgpe_set_adaptive_sampling(h, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_step_work(h, 5000), NPGPE_OK);
    assert_int_equal(npgpe_set_sigma_shape(h, 3), NPGPE_OK); /* any nonzero int is on */
    const double want[OPTIONS] = {1.0, 0, 0, 0, 1, 6, 0.25, 1, 2, 1, 3, 1, 0, 40, 1, 5000, 1};
    for (int o = 0; o < OPTIONS; ++o)
        if (get(h, o) != want[o])
            fail_msg("%s reads %g after its setter set %g", names[o], get(h, o), want[o]);
    npgpe_destroy(h);

    h = make(NPGPE_PGPE);
    assert_int_equal(npgpe_set_step_size(h, 0.125), NPGPE_OK);
    assert_true(get(h, NPGPE_OPTION_STEP_SIZE) == 0.125);
    npgpe_destroy(h);
}

static void test_set_option_is_the_typed_setter(void **state)
{
    (void)state;
    /* Same values through both paths give the same handle state. */
    npgpe *a = make(NPGPE_NEWTON), *b = make(NPGPE_NEWTON);
    assert_int_equal(npgpe_set_eigen_floor(a, 1e-3), NPGPE_OK);
    assert_int_equal(npgpe_set_option(b, NPGPE_OPTION_EIGEN_FLOOR, 1e-3), NPGPE_OK);
    assert_int_equal(npgpe_set_step_control(a, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(npgpe_set_option(b, NPGPE_OPTION_STEP_CONTROL, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    for (int o = 0; o < OPTIONS; ++o)
        assert_true(get(a, o) == get(b, o));

    /* Refusals: the same status, and nothing changes. */
    struct {
        int option;
        double value;
        npgpe_status want;
    } bad[] = {
        {NPGPE_OPTION_EIGEN_FLOOR, 0.0, NPGPE_EINVAL},
        {NPGPE_OPTION_EIGEN_FLOOR, 1.5, NPGPE_EINVAL},
        {NPGPE_OPTION_EIGEN_FLOOR, NAN, NPGPE_EINVAL},
        {NPGPE_OPTION_STEP_SIZE, 0.5, NPGPE_ESTATE},          /* Newton's step is 1 */
        {NPGPE_OPTION_CANDIDATE_EVALUATIONS, 0, NPGPE_EINVAL},
        {NPGPE_OPTION_CANDIDATE_EVALUATIONS, 1.5, NPGPE_EINVAL}, /* a count is integral */
        {NPGPE_OPTION_CANDIDATE_EVALUATIONS, 1048577, NPGPE_EINVAL},
        {NPGPE_OPTION_ANTITHETIC, 2, NPGPE_EINVAL},           /* a flag is 0 or 1 */
        {NPGPE_OPTION_ESTIMATOR, 2, NPGPE_EINVAL},
        {NPGPE_OPTION_SAFEGUARD, -1, NPGPE_EINVAL},
        {NPGPE_OPTION_SAMPLE_REUSE, 5, NPGPE_EINVAL},         /* fewer than the batch */
        {NPGPE_OPTION_MAX_PENDING, 0, NPGPE_EINVAL},
        {NPGPE_OPTION_MAX_PENDING, 16777217, NPGPE_EINVAL},
        {NPGPE_OPTION_STEP_WORK, 1073741825.0, NPGPE_EINVAL}, /* above 2^30 */
        {NPGPE_OPTION_STEP_WORK, 0.5, NPGPE_EINVAL},
        {NPGPE_OPTION_SIGMA_SHAPE, 0.5, NPGPE_EINVAL},
        {OPTIONS, 0, NPGPE_EINVAL},
        {-1, 0, NPGPE_EINVAL},
    };
    for (size_t k = 0; k < sizeof bad / sizeof *bad; ++k) {
        double before[OPTIONS];
        for (int o = 0; o < OPTIONS; ++o)
            before[o] = get(b, o);
        if (npgpe_set_option(b, (npgpe_option)bad[k].option, bad[k].value) != bad[k].want)
            fail_msg("option %d = %g: expected status %d", bad[k].option, bad[k].value, (int)bad[k].want);
        assert_true(strlen(npgpe_last_error(b)) > 0);
        for (int o = 0; o < OPTIONS; ++o)
            assert_true(get(b, o) == before[o]);
    }
    assert_int_equal(npgpe_set_eigen_floor(a, 1.5), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_step_size(a, 0.5), NPGPE_ESTATE);
    assert_int_equal(npgpe_set_candidate_evaluations(a, 0), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_estimator(a, (npgpe_estimator)2), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_sample_reuse(a, 5), NPGPE_EINVAL);

    double v = 42.0;
    assert_int_equal(npgpe_get_option(b, (npgpe_option)OPTIONS, &v), NPGPE_EINVAL);
    assert_true(v == 42.0);
    assert_int_equal(npgpe_get_option(b, NPGPE_OPTION_SAFEGUARD, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_get_option(NULL, NPGPE_OPTION_SAFEGUARD, &v), NPGPE_EINVAL);
    assert_int_equal(npgpe_set_option(NULL, NPGPE_OPTION_SAFEGUARD, 0), NPGPE_EINVAL);
    npgpe_destroy(a);
    npgpe_destroy(b);
}

static void test_options_refuse_change_after_the_first_sample(void **state)
{
    (void)state;
    npgpe *h = make(NPGPE_NEWTON);
    double theta[D];
    uint64_t id;
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    for (int o = 0; o < OPTIONS; ++o) {
        const double before = get(h, o);
        const double other = o == NPGPE_OPTION_MAX_PENDING ? 4 : o == NPGPE_OPTION_EIGEN_FLOOR ? 0.5 : before == 0 ? 1 : 0;
        if (o == NPGPE_OPTION_SAMPLE_REUSE || o == NPGPE_OPTION_CANDIDATE_EVALUATIONS)
            continue; /* 1 is out of range for sample_reuse; 0 for candidate_evaluations */
        if (o == NPGPE_OPTION_STEP_WORK) { /* how a step's work is divided may change at any time */
            assert_int_equal(npgpe_set_option(h, (npgpe_option)o, other), NPGPE_OK);
            assert_true(get(h, o) == other);
            continue;
        }
        if (npgpe_set_option(h, (npgpe_option)o, other) != NPGPE_ESTATE)
            fail_msg("%s changed after the first sample", names[o]);
        assert_true(get(h, o) == before);
    }
    assert_int_equal(npgpe_set_option(h, NPGPE_OPTION_CANDIDATE_EVALUATIONS, 2), NPGPE_ESTATE);
    assert_int_equal(npgpe_set_option(h, NPGPE_OPTION_SAMPLE_REUSE, 40), NPGPE_ESTATE);
    npgpe_destroy(h);
}

/* Four settings on a Newton handle of batch 4 < 6 coefficients, set in all
 * 24 orders. `odd` makes max_pending 5, which antithetic sampling cannot
 * use. Fills values[] with the options read after the last setter, theta
 * with the first sample, msg with its message; returns its status. */
typedef struct {
    double values[OPTIONS];
    double theta[D];
    char msg[256];
    npgpe_status first_sample;
} outcome;

static npgpe *set_in_order(int order, int odd, outcome *out)
{
    const struct {
        int option;
        double value;
    } settings[4] = {
        {NPGPE_OPTION_MAX_PENDING, odd ? 5 : 6},
        {NPGPE_OPTION_ANTITHETIC, 1},
        {NPGPE_OPTION_SAMPLE_REUSE, 12},
        {NPGPE_OPTION_ESTIMATOR, NPGPE_ESTIMATOR_REGRESSION},
    };
    int left[4] = {0, 1, 2, 3}, n = 4;
    npgpe *h = make_with_batch(NPGPE_NEWTON, 4);
    for (int k = order; n > 0; k /= n, --n) { /* order's digits in base 4, 3, 2, 1 pick the next setting */
        const int pick = left[k % n];
        left[k % n] = left[n - 1];
        if (npgpe_set_option(h, (npgpe_option)settings[pick].option, settings[pick].value) != NPGPE_OK)
            fail_msg("order %d: %s = %g refused: %s", order, names[settings[pick].option], settings[pick].value,
                     npgpe_last_error(h));
    }
    for (int o = 0; o < OPTIONS; ++o)
        out->values[o] = get(h, o);
    for (int k = 0; k < 4; ++k)
        assert_true(out->values[settings[k].option] == settings[k].value);
    uint64_t id = 0;
    out->first_sample = npgpe_sample(h, out->theta, &id);
    snprintf(out->msg, sizeof out->msg, "%s", npgpe_last_error(h));
    return h;
}

static void test_setters_in_any_order_give_the_same_state_and_first_sample(void **state)
{
    (void)state;
    outcome first[2], now;
    for (int odd = 0; odd <= 1; ++odd)
        for (int order = 0; order < 24; ++order) {
            npgpe *h = set_in_order(order, odd, order == 0 ? &first[odd] : &now);
            const outcome *o = order == 0 ? &first[odd] : &now;
            assert_int_equal(o->first_sample, odd ? NPGPE_EINVAL : NPGPE_OK);
            assert_int_equal(npgpe_asks_left(h), odd ? 4 : 3);
            assert_int_equal(npgpe_pending(h), odd ? 0 : 1);
            if (odd) { /* the message names both options */
                assert_non_null(strstr(o->msg, "antithetic"));
                assert_non_null(strstr(o->msg, "max_pending"));
            }
            assert_memory_equal(o->values, first[odd].values, sizeof o->values);
            assert_string_equal(o->msg, first[odd].msg);
            if (!odd)
                assert_memory_equal(o->theta, first[0].theta, sizeof o->theta);
            npgpe_destroy(h);
        }

    /* After the refusal nothing has changed: an even max_pending makes the
     * same first sample as the handles that had it from the start. */
    npgpe *h = set_in_order(5, 1, &now);
    assert_int_equal(npgpe_set_max_pending(h, 6), NPGPE_OK);
    uint64_t id = 0;
    assert_int_equal(npgpe_sample(h, now.theta, &id), NPGPE_OK);
    assert_memory_equal(now.theta, first[0].theta, sizeof now.theta);
    npgpe_destroy(h);
}

static void test_option_info_describes_each_option(void **state)
{
    (void)state;
    for (int o = 0; o < OPTIONS; ++o) {
        const char *name = NULL;
        double lo = NAN, hi = NAN;
        int newton = -1, pgpe = -1;
        assert_int_equal(npgpe_option_info((npgpe_option)o, NPGPE_NEWTON, &name, &lo, &hi, NULL, &newton), NPGPE_OK);
        assert_int_equal(npgpe_option_info((npgpe_option)o, NPGPE_PGPE, NULL, NULL, NULL, NULL, &pgpe), NPGPE_OK);
        assert_string_equal(name, names[o]);
        assert_true(lo <= hi);
        /* Which methods each applies to, as the setters' documentation says. */
        const int any = o == NPGPE_OPTION_GRADIENT_BASELINE || o == NPGPE_OPTION_ANTITHETIC ||
                        o == NPGPE_OPTION_MAX_PENDING || o == NPGPE_OPTION_SIGMA_ADAPTATION;
        assert_int_equal(newton, o != NPGPE_OPTION_STEP_SIZE);
        assert_int_equal(pgpe, any || o == NPGPE_OPTION_STEP_SIZE);
    }
    double lo, hi;
    assert_int_equal(npgpe_option_info(NPGPE_OPTION_EIGEN_FLOOR, NPGPE_NEWTON, NULL, &lo, &hi, NULL, NULL), NPGPE_OK);
    assert_true(lo > 0.0 && lo <= DBL_MIN && hi == 1.0); /* (0, 1] */
    assert_int_equal(npgpe_option_info(NPGPE_OPTION_MAX_PENDING, NPGPE_NEWTON, NULL, &lo, &hi, NULL, NULL), NPGPE_OK);
    assert_true(lo == 1.0 && hi == 16777216.0); /* [1, 2^24] */
    const char *name = "untouched";
    assert_int_equal(npgpe_option_info((npgpe_option)OPTIONS, NPGPE_NEWTON, &name, NULL, NULL, NULL, NULL), NPGPE_EINVAL);
    assert_int_equal(npgpe_option_info(NPGPE_OPTION_SAFEGUARD, (npgpe_method)3, &name, NULL, NULL, NULL, NULL), NPGPE_EINVAL);
    assert_string_equal(name, "untouched");
}

/* After a search whose candidates adaptive sampling evaluated repeatedly
 * (the recommended handle on a noisy quadratic), before the next batch, the
 * options may change: whatever a setter accepts there leaves a handle that
 * npgpe_save writes (or refuses, for options that do not fit together, which
 * the next batch start refuses too) and npgpe_load takes back to the same
 * bytes. */
static void test_options_changed_after_a_search_leave_a_loadable_handle(void **state)
{
    (void)state;
    static unsigned char blob[1 << 16], again[1 << 16], third[1 << 16];
    const double mu[D] = {0.5, -1.0}, sigma[D] = {0.2, 0.3};
    const quadratic q = quadratic_make(D);
    npgpe *h = NULL;
    assert_int_equal(npgpe_create_recommended(&h, D, mu, sigma, 11), NPGPE_OK);
    uint64_t lcg = 12345;
    int repeated = 0, after = 0;
    for (int phase = 0; phase < 400 && !after; ++phase) {
        double theta[D];
        uint64_t id;
        while (npgpe_asks_left(h) > 0) {
            assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
            lcg = lcg * 6364136223846793005u + 1442695040888963407u;
            const double u = (double)(lcg >> 11) / 9007199254740992.0 - 0.5; /* uniform, sd 0.29 */
            assert_int_equal(npgpe_report_return(h, id, quadratic_value(&q, theta) + 0.1 * u), NPGPE_OK);
        }
        const size_t iteration = npgpe_iteration(h);
        assert_int_equal(npgpe_step(h), NPGPE_OK);
        /* A step-length phase whose candidates are each evaluated more than
         * once, then the end of its iteration. */
        const int searching = npgpe_iteration(h) == iteration && npgpe_asks_left(h) != npgpe_batch_size(h);
        after = repeated && npgpe_iteration(h) != iteration;
        repeated |= searching && npgpe_asks_left(h) > 2;
    }
    assert_true(after);
    size_t n = 0;
    assert_int_equal(npgpe_save(h, blob, sizeof blob, &n), NPGPE_OK);
    const double values[] = {0, 1, 2, 3, 8, 64, 1000};
    int accepted = 0;
    for (int o = 0; o < OPTIONS; ++o)
        for (size_t k = 0; k < sizeof values / sizeof *values; ++k) {
            npgpe *g = NULL;
            assert_int_equal(npgpe_load(&g, blob, n), NPGPE_OK);
            if (npgpe_set_option(g, (npgpe_option)o, values[k]) == NPGPE_OK) {
                ++accepted;
                size_t m = 0, m2 = 0;
                const npgpe_status st = npgpe_save(g, again, sizeof again, &m);
                if (st == NPGPE_OK) {
                    npgpe *g2 = NULL;
                    char why[256];
                    if (npgpe_load(&g2, again, m) != NPGPE_OK) {
                        npgpe_validate_checkpoint(again, m, why, sizeof why);
                        fail_msg("%s = %g after a search: the saved handle does not load: %s",
                                 names[o], values[k], why);
                    }
                    assert_int_equal(npgpe_save(g2, third, sizeof third, &m2), NPGPE_OK);
                    assert_true(m2 == m && memcmp(again, third, m) == 0);
                    npgpe_destroy(g2);
                } else {
                    assert_int_equal(st, NPGPE_EINVAL);
                }
            }
            npgpe_destroy(g);
        }
    assert_true(accepted > OPTIONS); /* between batches: most values are accepted */
    npgpe_destroy(h);
}

/* A search abandoned at iteration 0 leaves its estimates behind (the last
 * step's getters show them); switching to the unit step after that is a
 * state npgpe_load takes back. */
static void test_unit_step_after_an_abandoned_first_search_saves_and_loads(void **state)
{
    (void)state;
    static unsigned char blob[1 << 16];
    const quadratic q = quadratic_make(D);
    npgpe *h = make(NPGPE_NEWTON);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK);
    assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    assert_int_equal(npgpe_iteration(h), 0); /* the search's candidates are due */
    assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
    double g[D];
    assert_int_equal(npgpe_get_gradient(h, g), NPGPE_OK);
    assert_false(g[0] == 0.0 && g[1] == 0.0);
    assert_int_equal(npgpe_set_step_control(h, NPGPE_STEP_UNIT), NPGPE_OK);
    size_t n = 0;
    assert_int_equal(npgpe_save(h, blob, sizeof blob, &n), NPGPE_OK);
    npgpe *g2 = NULL;
    char why[256] = "";
    npgpe_validate_checkpoint(blob, n, why, sizeof why);
    assert_string_equal(why, "");
    assert_int_equal(npgpe_load(&g2, blob, n), NPGPE_OK);
    npgpe_destroy(g2);
    npgpe_destroy(h);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_new_handles_read_the_documented_defaults),
    cmocka_unit_test(test_getters_return_what_the_typed_setters_set),
    cmocka_unit_test(test_set_option_is_the_typed_setter),
    cmocka_unit_test(test_options_refuse_change_after_the_first_sample),
    cmocka_unit_test(test_setters_in_any_order_give_the_same_state_and_first_sample),
    cmocka_unit_test(test_option_info_describes_each_option),
    cmocka_unit_test(test_options_changed_after_a_search_leave_a_loadable_handle),
    cmocka_unit_test(test_unit_step_after_an_abandoned_first_search_saves_and_loads),
)
