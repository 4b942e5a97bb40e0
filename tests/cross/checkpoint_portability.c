/*
 * Prints the sample and mean sequence of a fixed set of runs, one line per
 * ask and per step, every double as the hex of its IEEE-754 bits, so that
 * two platforms' outputs can be compared with cmp. The runs cover each
 * method, estimator and step control, antithetic pairs and sigma adaptation.
 *
 *   checkpoint_portability full          the uninterrupted runs
 *   checkpoint_portability save DIR      each run up to its checkpoint, which
 *                                        is written to DIR/<run>.npgpe
 *   checkpoint_portability resume DIR    each run from DIR/<run>.npgpe to its end
 *
 * The output of `save` followed by that of `resume` is the output of `full`
 * when the checkpoint resumes bit-identically, whichever platforms ran them.
 * The checkpoint is taken mid-batch (after an odd number of tells, so that an
 * antithetic run has a told sample pending) or inside a line search or trust
 * region phase. Returns use +, -, * and / only, exact in IEEE-754.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#define MAX_DIM 6
#define ITERATIONS 12
#define BLOB_CAP (1 << 20)

typedef struct {
    const char *name;
    npgpe_method method;
    size_t dim, batch;
    npgpe_estimator estimator;
    npgpe_step_control control;
    int antithetic, sigma_adaptation;
    size_t checkpoint_after; /* tells before the checkpoint */
} run_config;

static const run_config runs[] = {
    {"newton-score-unit", NPGPE_NEWTON, 5, 40, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 0, 0, 5 * 40 + 17},
    {"newton-score-line-search", NPGPE_NEWTON, 4, 30, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_LINE_SEARCH, 0,
     0, 4 * 30 + 3},
    {"newton-regression-trust-region", NPGPE_NEWTON, 3, 24, NPGPE_ESTIMATOR_REGRESSION,
     NPGPE_STEP_TRUST_REGION, 0, 0, 6 * 24 + 1},
    {"newton-antithetic-sigma", NPGPE_NEWTON, 6, 48, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 1,
     3 * 48 + 21},
    {"natural-antithetic", NPGPE_NATURAL, 3, 16, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 0, 5 * 16 + 7},
    {"pgpe-sigma", NPGPE_PGPE, 2, 10, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 0, 1, 7 * 10 + 5},
};

enum mode { FULL, SAVE, RESUME };

static unsigned char blob[BLOB_CAP];

/* A concave quadratic with coupled coordinates, bounded below so that a wild
 * step of a small batch keeps the returns moderate. */
static double objective(const double *theta, size_t dim)
{
    double q = 0.0;
    for (size_t i = 0; i < dim; ++i) {
        const double e = theta[i] - 0.5 * (double)(i + 1);
        const double next = i + 1 < dim ? theta[i + 1] : 0.0;
        q += (double)(i + 1) * e * e + 0.25 * e * next;
    }
    return 10.0 - q / (1.0 + q / 50.0);
}

static unsigned long long bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long long)u;
}

static void print_doubles(const char *run, const char *what, unsigned long long tag, const double *v,
                          size_t n)
{
    printf("%s %s %llu", run, what, tag);
    for (size_t i = 0; i < n; ++i)
        printf(" %016llx", bits(v[i]));
    putchar('\n');
}

static int fail(const run_config *c, npgpe *h, const char *what, npgpe_status s)
{
    fprintf(stderr, "%s: %s: %s: %s\n", c->name, what, npgpe_status_string(s), npgpe_last_error(h));
    npgpe_destroy(h);
    return 1;
}

static npgpe *create(const run_config *c)
{
    double mean0[MAX_DIM], sigma[MAX_DIM];
    npgpe *h = NULL;
    for (size_t i = 0; i < c->dim; ++i) {
        mean0[i] = -0.25 * (double)i;
        sigma[i] = 0.3 + 0.05 * (double)i;
    }
    if (npgpe_create(&h, c->method, c->dim, mean0, sigma, c->batch, 20261215u + c->dim) != NPGPE_OK)
        return NULL;
    int ok = 1;
    if (c->method == NPGPE_NEWTON) {
        ok = ok && npgpe_set_estimator(h, c->estimator) == NPGPE_OK;
        ok = ok && npgpe_set_step_control(h, c->control) == NPGPE_OK;
        if (c->control == NPGPE_STEP_TRUST_REGION)
            ok = ok && npgpe_set_candidate_evaluations(h, 2) == NPGPE_OK;
    } else if (c->method == NPGPE_PGPE) {
        ok = ok && npgpe_set_step_size(h, 0.05) == NPGPE_OK;
    } else {
        ok = ok && npgpe_set_step_size(h, 0.2) == NPGPE_OK;
    }
    ok = ok && npgpe_set_antithetic(h, c->antithetic) == NPGPE_OK;
    ok = ok && npgpe_set_sigma_adaptation(h, c->sigma_adaptation) == NPGPE_OK;
    if (!ok) {
        npgpe_destroy(h);
        return NULL;
    }
    return h;
}

static int load(const run_config *c, const char *dir, npgpe **h)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.npgpe", dir, c->name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "%s: cannot read %s\n", c->name, path);
        return 1;
    }
    const size_t len = fread(blob, 1, sizeof blob, f);
    fclose(f);
    const npgpe_status s = npgpe_load(h, blob, len);
    if (s != NPGPE_OK) {
        char msg[256];
        npgpe_validate_checkpoint(blob, len, msg, sizeof msg);
        fprintf(stderr, "%s: npgpe_load: %s: %s\n", c->name, npgpe_status_string(s), msg);
        return 1;
    }
    return 0;
}

static int save(const run_config *c, const char *dir, npgpe *h)
{
    char path[4096];
    size_t len = 0;
    const npgpe_status s = npgpe_save(h, blob, sizeof blob, &len);
    if (s != NPGPE_OK)
        return fail(c, h, "npgpe_save", s);
    snprintf(path, sizeof path, "%s/%s.npgpe", dir, c->name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(blob, 1, len, f) != len || fclose(f) != 0) {
        fprintf(stderr, "%s: cannot write %s\n", c->name, path);
        return 1;
    }
    return 0;
}

static int run(const run_config *c, enum mode mode, const char *dir)
{
    npgpe *h = NULL;
    if (mode == RESUME) {
        if (load(c, dir, &h))
            return 1;
    } else if (!(h = create(c))) {
        fprintf(stderr, "%s: cannot create the optimizer\n", c->name);
        return 1;
    }
    double theta[MAX_DIM], mu[MAX_DIM], sigma[MAX_DIM];
    size_t told = 0;
    npgpe_status s;
    while (npgpe_iteration(h) < ITERATIONS) {
        if (npgpe_asks_left(h) == 0) {
            const size_t it = npgpe_iteration(h);
            s = npgpe_step(h);
            if (s == NPGPE_ENUMERIC) {
                printf("%s discard %zu\n", c->name, it);
                npgpe_discard_batch(h);
                continue;
            }
            if (s != NPGPE_OK)
                return fail(c, h, "npgpe_step", s);
            if (npgpe_iteration(h) != it) {
                npgpe_get_mean(h, mu);
                npgpe_get_sigma(h, sigma);
                print_doubles(c->name, "mu", npgpe_iteration(h), mu, c->dim);
                print_doubles(c->name, "sigma", npgpe_iteration(h), sigma, c->dim);
            }
            continue;
        }
        uint64_t id;
        if ((s = npgpe_sample(h, theta, &id)) != NPGPE_OK)
            return fail(c, h, "npgpe_sample", s);
        print_doubles(c->name, "theta", (unsigned long long)id, theta, c->dim);
        if ((s = npgpe_report_return(h, id, objective(theta, c->dim))) != NPGPE_OK)
            return fail(c, h, "npgpe_report_return", s);
        if (mode == SAVE && ++told == c->checkpoint_after) {
            const int rc = save(c, dir, h);
            npgpe_destroy(h);
            return rc;
        }
    }
    npgpe_destroy(h);
    return 0;
}

int main(int argc, char **argv)
{
    enum mode mode;
    if (argc == 2 && strcmp(argv[1], "full") == 0)
        mode = FULL;
    else if (argc == 3 && strcmp(argv[1], "save") == 0)
        mode = SAVE;
    else if (argc == 3 && strcmp(argv[1], "resume") == 0)
        mode = RESUME;
    else {
        fprintf(stderr, "usage: %s full | save DIR | resume DIR\n", argv[0]);
        return 2;
    }
    for (size_t r = 0; r < sizeof runs / sizeof runs[0]; ++r)
        if (run(&runs[r], mode, argc == 3 ? argv[2] : NULL))
            return 1;
    return 0;
}
