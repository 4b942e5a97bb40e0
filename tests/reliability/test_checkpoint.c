/* Checkpoints: a run saved at any point (mid-batch with samples pending, with
 * half-told antithetic pairs, inside a step-length phase, at a boundary) and
 * loaded in a new process (this executable re-executed with --resume)
 * continues bit-identically: the same ids, the same theta sequence, the same
 * statuses and the same mu and sigma trajectory as the uninterrupted run, for
 * every method and option. And every damaged, truncated, extended,
 * wrong-version, foreign or inconsistent blob is NPGPE_ECORRUPT with a message
 * and no handle. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include <npgpe.h>

#include "blob_format.h"
#include "sampling_options.h"
#include "data/v1_blobs.h"
#include "data/v2_blobs.h"

#define MAXD 3
#define MAXFLIGHT 64
#define FOLLOWING_PHASES 30

typedef struct {
    const char *name;
    npgpe_method method;
    size_t dim, batch, max_pending;
    npgpe_baseline grad_baseline, hess_baseline;
    int double_sampling, antithetic, sigma_adaptation;
    npgpe_estimator estimator;
    npgpe_step_control step_control;
    size_t candidate_evaluations;
    size_t phases_before;  /* whole phases run before the save */
    size_t asked_at_save;  /* then this many asked (at most what the phase has left) */
    unsigned told_at_save; /* bit k: the k-th of those told before the save */
} config;

typedef struct {
    uint64_t id;
    double theta[MAXD];
} flight;

typedef struct {
    flight f[MAXFLIGHT];
    size_t n;
} in_flight;

static const config configs[] = {
    {"PGPE", NPGPE_PGPE, 3, 12, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 0, 0,
     NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"PGPE antithetic, sigma adaptation", NPGPE_PGPE, 3, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 1, 1, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"PGPE saved before anything", NPGPE_PGPE, 2, 6, 0, NPGPE_BASELINE_NONE, NPGPE_BASELINE_OPTIMAL,
     1, 0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 0, 0, 0},
    {"natural, no baseline", NPGPE_NATURAL, 3, 12, 0, NPGPE_BASELINE_NONE, NPGPE_BASELINE_OPTIMAL, 1,
     0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 3, 5, 0x0b},
    {"natural antithetic, max_pending 8", NPGPE_NATURAL, 3, 12, 8, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 1, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 1, 7, 0x1e},
    {"Newton", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 0, 0,
     NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"Newton antithetic", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 1,
     0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"Newton single sampling, no Hessian baseline", NPGPE_NEWTON, 2, 10, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_NONE, 0, 0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 4, 9, 0x155},
    {"Newton saved at a batch boundary", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_UNIT, 1, 3, 0, 0},
    {"Newton regression", NPGPE_NEWTON, 2, 12, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 0,
     0, NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"Newton regression antithetic", NPGPE_NEWTON, 2, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 1, 0, NPGPE_ESTIMATOR_REGRESSION, NPGPE_STEP_UNIT, 1, 2, 7, 0x1e},
    {"Newton line search, saved in a candidate phase", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_LINE_SEARCH, 3, 3, 4, 0x5},
    {"Newton line search, saved in a batch", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 0, 0, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_LINE_SEARCH, 1, 4, 7, 0x1e},
    {"Newton trust region antithetic, sigma adaptation, saved in a candidate phase", NPGPE_NEWTON, 3,
     12, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 1, 1, NPGPE_ESTIMATOR_SCORE,
     NPGPE_STEP_TRUST_REGION, 2, 1, 3, 0x2},
    {"Newton trust region, saved in a batch", NPGPE_NEWTON, 3, 12, 0, NPGPE_BASELINE_OPTIMAL,
     NPGPE_BASELINE_OPTIMAL, 1, 0, 1, NPGPE_ESTIMATOR_SCORE, NPGPE_STEP_TRUST_REGION, 1, 6, 7, 0x1e},
    {"Newton regression, sample reuse, line search, adaptive sampling, sigma shaping, saved in a batch", NPGPE_NEWTON,
     3, 4, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 1, 1, NPGPE_ESTIMATOR_REGRESSION,
     NPGPE_STEP_LINE_SEARCH, 1, 9, 3, 0x5},
    {"Newton regression, sample reuse, trust region, saved after a full ring", NPGPE_NEWTON, 2, 4, 0,
     NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 0, 1, NPGPE_ESTIMATOR_REGRESSION,
     NPGPE_STEP_TRUST_REGION, 2, 14, 1, 0x1},
    /* Each candidate enters the ring once, with its 3 evaluations. */
    {"Newton regression, sample reuse, line search, saved in a candidate phase", NPGPE_NEWTON, 3, 4, 0,
     NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 1, 1, 0, NPGPE_ESTIMATOR_REGRESSION,
     NPGPE_STEP_LINE_SEARCH, 3, 6, 2, 0x1},
    /* Once a repeated candidate has shown the returns exact, a batch is one
     * sample: saved with it asked, untold. */
    {"Newton regression, sample reuse, adaptive sampling, saved in a batch of one exact sample", NPGPE_NEWTON,
     2, 4, 0, NPGPE_BASELINE_OPTIMAL, NPGPE_BASELINE_OPTIMAL, 0, 1, 1, NPGPE_ESTIMATOR_REGRESSION,
     NPGPE_STEP_LINE_SEARCH, 1, 9, 1, 0x0},
};
#define N_CONFIGS (sizeof configs / sizeof configs[0])

static size_t config_named(const char *name)
{
    for (size_t i = 0; i < N_CONFIGS; ++i)
        if (strcmp(configs[i].name, name) == 0)
            return i;
    fail_msg("no configuration %s", name);
    return 0;
}
#define CANDIDATE_MEANS config_named("Newton regression, sample reuse, line search, saved in a candidate phase")
#define SIGMA_SHAPING \
    config_named("Newton regression, sample reuse, line search, adaptive sampling, sigma shaping, saved in a batch")
#define ONE_EXACT_SAMPLE \
    config_named("Newton regression, sample reuse, adaptive sampling, saved in a batch of one exact sample")

/* This executable, as it was started: under valgrind /proc/self/exe would be
 * valgrind itself. */
static const char *self_path = "/proc/self/exe";

/* 5 - q / (1 + q / 100), q = sum (i+1) (theta_i - 1)^2: bounded, so every
 * return is finite however far a step throws the mean. */
static double objective(const double *theta, size_t dim)
{
    double q = 0.0;
    for (size_t i = 0; i < dim; ++i)
        q += (double)(i + 1) * (theta[i] - 1.0) * (theta[i] - 1.0);
    return 5.0 - q / (1.0 + q / 100.0);
}

static void log_bytes(FILE *log, const void *p, size_t n)
{
    if (log)
        assert_int_equal(fwrite(p, 1, n, log), n);
}

static void log_status(FILE *log, npgpe_status s)
{
    const int32_t v = (int32_t)s;
    log_bytes(log, &v, sizeof v);
}

static npgpe *make(const config *c)
{
    const double mean0[MAXD] = {0.2, -0.4, 0.9}, sigma[MAXD] = {0.3, 0.2, 0.5};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, c->method, c->dim, mean0, sigma, c->batch, 777), NPGPE_OK);
    set_sampling_options(h, c->method, 0.05, 0.5, c->grad_baseline, c->hess_baseline, c->double_sampling,
                         c->max_pending, c->antithetic);
    if (c->method == NPGPE_NEWTON) { /* the setters may come in any order */
        /* Named options: a ring of twice the fit's coefficients. */
        if (strstr(c->name, "sample reuse"))
            assert_int_equal(npgpe_set_sample_reuse(h, (c->dim + 1) * (c->dim + 2)), NPGPE_OK);
        if (strstr(c->name, "adaptive sampling"))
            assert_int_equal(npgpe_set_adaptive_sampling(h, 1), NPGPE_OK);
        if (strstr(c->name, "sigma shaping"))
            assert_int_equal(npgpe_set_sigma_shape(h, 1), NPGPE_OK);
        assert_int_equal(npgpe_set_estimator(h, c->estimator), NPGPE_OK);
        assert_int_equal(npgpe_set_step_control(h, c->step_control), NPGPE_OK);
        assert_int_equal(npgpe_set_candidate_evaluations(h, c->candidate_evaluations), NPGPE_OK);
    }
    assert_int_equal(npgpe_set_sigma_adaptation(h, c->sigma_adaptation), NPGPE_OK);
    return h;
}

static size_t window(const npgpe *h, const config *c)
{
    const size_t free_slots = (c->max_pending ? c->max_pending : c->batch) - npgpe_pending(h);
    const size_t left = npgpe_asks_left(h);
    return left < free_slots ? left : free_slots;
}

static void ask(npgpe *h, const config *c, in_flight *fl, size_t k, FILE *log)
{
    for (size_t n = 0; n < k; ++n) {
        flight *f = &fl->f[fl->n++];
        assert_true(fl->n <= MAXFLIGHT);
        assert_int_equal(npgpe_sample(h, f->theta, &f->id), NPGPE_OK);
        log_bytes(log, &f->id, sizeof f->id);
        log_bytes(log, f->theta, c->dim * sizeof(double));
    }
}

static void tell(npgpe *h, const config *c, in_flight *fl, size_t k, FILE *log)
{
    const npgpe_status s = npgpe_report_return(h, fl->f[k].id, objective(fl->f[k].theta, c->dim));
    log_status(log, s);
    assert_int_equal(s, NPGPE_OK);
    fl->f[k] = fl->f[--fl->n];
}

/* Finishes the current phase: asks what it has left (in windows of the free
 * pending slots), tells everything in flight in a scrambled order, steps, and
 * logs the new mean, sigma and what the step used. */
static void finish_phase(npgpe *h, const config *c, in_flight *fl, FILE *log)
{
    for (;;) {
        ask(h, c, fl, window(h, c), log);
        if (fl->n == 0)
            break;
        while (fl->n > 0)
            tell(h, c, fl, (fl->n * 7 + 3) % fl->n, log);
        if (npgpe_asks_left(h) == 0)
            break;
    }
    npgpe_status s = npgpe_step(h);
    log_status(log, s);
    if (s != NPGPE_OK) {
        assert_int_equal(s, NPGPE_ENUMERIC);
        assert_int_equal(npgpe_discard_batch(h), NPGPE_OK);
    }
    double v[MAXD * MAXD], b[2];
    unsigned flags = 0;
    assert_int_equal(npgpe_get_mean(h, v), NPGPE_OK);
    log_bytes(log, v, c->dim * sizeof(double));
    assert_int_equal(npgpe_get_sigma(h, v), NPGPE_OK);
    log_bytes(log, v, c->dim * sizeof(double));
    assert_int_equal(npgpe_get_gradient(h, v), NPGPE_OK);
    log_bytes(log, v, c->dim * sizeof(double));
    if (c->method == NPGPE_NEWTON) {
        assert_int_equal(npgpe_get_hessian(h, v), NPGPE_OK);
        log_bytes(log, v, c->dim * c->dim * sizeof(double));
    }
    assert_int_equal(npgpe_get_baselines(h, &b[0], &b[1]), NPGPE_OK);
    log_bytes(log, b, sizeof b);
    assert_int_equal(npgpe_get_step_flags(h, &flags), NPGPE_OK);
    log_bytes(log, &flags, sizeof flags);
    const uint64_t it = npgpe_iteration(h), left = npgpe_asks_left(h);
    log_bytes(log, &it, sizeof it);
    log_bytes(log, &left, sizeof left);
}

/* Runs to the save point: whole phases, then a part of one. */
static void run_to_save_point(npgpe *h, const config *c, in_flight *fl)
{
    fl->n = 0;
    for (size_t p = 0; p < c->phases_before; ++p)
        finish_phase(h, c, fl, NULL);
    size_t a = c->asked_at_save, w = window(h, c);
    ask(h, c, fl, a < w ? a : w, NULL);
    if (strstr(c->name, "candidate phase")) /* its size is not the batch's */
        assert_int_not_equal(npgpe_asks_left(h) + fl->n, c->batch);
    if (strstr(c->name, "batch of one")) {
        double sd = -1.0;
        assert_int_equal(npgpe_get_noise_estimate(h, &sd), NPGPE_OK);
        assert_true(npgpe_asks_left(h) + fl->n == 1 && sd == 0.0);
    }
    /* Tell the chosen ones; in_flight keeps the others in ask order. */
    in_flight keep = {.n = 0};
    for (size_t k = 0; k < fl->n; ++k) {
        if (c->told_at_save & (1u << k))
            assert_int_equal(npgpe_report_return(h, fl->f[k].id, objective(fl->f[k].theta, c->dim)),
                             NPGPE_OK);
        else
            keep.f[keep.n++] = fl->f[k];
    }
    *fl = keep;
}

static void run_after(npgpe *h, const config *c, in_flight *fl, FILE *log)
{
    finish_phase(h, c, fl, log);
    for (size_t p = 0; p < FOLLOWING_PHASES; ++p)
        finish_phase(h, c, fl, log);
}

static unsigned char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    const long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc(n > 0 ? (size_t)n : 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static void write_file(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(p, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static unsigned char *save(const npgpe *h, size_t *len)
{
    size_t n = 0;
    assert_int_equal(npgpe_save(h, NULL, 0, &n), NPGPE_OK);
    unsigned char *buf = malloc(n);
    assert_non_null(buf);
    assert_int_equal(npgpe_save(h, buf, n, len), NPGPE_OK);
    assert_int_equal(*len, n);
    return buf;
}

/* The second process: --resume CONFIG BLOB FLIGHTS LOG. What the host kept
 * across the restart: the blob and its own record of the samples in flight. */
static int resume_main(int argc, char **argv)
{
    if (argc != 6)
        return 2;
    const config *c = &configs[atoi(argv[2])];
    size_t len = 0, flen = 0;
    unsigned char *blob = read_file(argv[3], &len);
    unsigned char *flights = read_file(argv[4], &flen);
    if (!blob || !flights || flen % sizeof(flight) != 0)
        return 3;
    in_flight fl;
    fl.n = flen / sizeof(flight);
    memcpy(fl.f, flights, flen);
    npgpe *h = NULL;
    if (npgpe_load(&h, blob, len) != NPGPE_OK)
        return 4;
    FILE *log = fopen(argv[5], "wb");
    if (!log)
        return 5;
    run_after(h, c, &fl, log);
    fclose(log);
    npgpe_destroy(h);
    free(blob);
    free(flights);
    return 0;
}

static void test_resumed_run_continues_bit_identically_in_a_new_process(void **state)
{
    (void)state;
    char dir[] = "/tmp/npgpe-checkpoint-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char blob_path[96], flight_path[96], ref_path[96], resumed_path[96];
    snprintf(blob_path, sizeof blob_path, "%s/blob", dir);
    snprintf(flight_path, sizeof flight_path, "%s/flights", dir);
    snprintf(ref_path, sizeof ref_path, "%s/reference", dir);
    snprintf(resumed_path, sizeof resumed_path, "%s/resumed", dir);
    for (size_t i = 0; i < N_CONFIGS; ++i) {
        const config *c = &configs[i];
        in_flight fl;

        /* The uninterrupted run. */
        npgpe *h = make(c);
        run_to_save_point(h, c, &fl);
        FILE *ref = fopen(ref_path, "wb");
        assert_non_null(ref);
        double mu_before[MAXD], mu_after[MAXD];
        assert_int_equal(npgpe_get_mean(h, mu_before), NPGPE_OK);
        run_after(h, c, &fl, ref);
        assert_int_equal(fclose(ref), 0);
        assert_int_equal(npgpe_get_mean(h, mu_after), NPGPE_OK);
        assert_memory_not_equal(mu_before, mu_after, c->dim * sizeof(double)); /* it moved */
        npgpe_destroy(h);

        /* The same run, saved, and resumed by another process. */
        h = make(c);
        run_to_save_point(h, c, &fl);
        size_t len = 0;
        unsigned char *blob = save(h, &len);
        npgpe_destroy(h);
        write_file(blob_path, blob, len);
        write_file(flight_path, fl.f, fl.n * sizeof(flight));
        free(blob);
        char index[16];
        snprintf(index, sizeof index, "%zu", i);
        const pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            char *args[] = {"test_checkpoint", "--resume", index, blob_path, flight_path, resumed_path, NULL};
            execv(self_path, args);
            _exit(127);
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            fail_msg("%s: the resuming process failed (status %d)", c->name, status);

        size_t n_ref = 0, n_res = 0;
        unsigned char *a = read_file(ref_path, &n_ref), *b = read_file(resumed_path, &n_res);
        assert_non_null(a);
        assert_non_null(b);
        if (n_ref != n_res || memcmp(a, b, n_ref) != 0)
            fail_msg("%s: the resumed run differs from the uninterrupted one (%zu vs %zu log bytes)",
                     c->name, n_ref, n_res);
        free(a);
        free(b);
    }
    remove(blob_path);
    remove(flight_path);
    remove(ref_path);
    remove(resumed_path);
    rmdir(dir);
}

/* The blob of configs[i] at its save point; *h the handle that saved it. */
static unsigned char *saved_config(size_t i, npgpe **h, size_t *len)
{
    in_flight fl;
    *h = make(&configs[i]);
    run_to_save_point(*h, &configs[i], &fl);
    return save(*h, len);
}

static void test_load_then_save_gives_the_same_blob(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_CONFIGS; ++i) {
        npgpe *h;
        size_t len = 0, len2 = 0;
        unsigned char *blob = saved_config(i, &h, &len);
        npgpe *g = NULL;
        assert_int_equal(npgpe_load(&g, blob, len), NPGPE_OK);
        unsigned char *again = save(g, &len2);
        assert_int_equal(len, len2);
        assert_memory_equal(blob, again, len);
        assert_int_equal(npgpe_pending(g), npgpe_pending(h));
        assert_int_equal(npgpe_iteration(g), npgpe_iteration(h));
        assert_int_equal(npgpe_asks_left(g), npgpe_asks_left(h));
        char msg[256] = "x";
        assert_int_equal(npgpe_validate_checkpoint(blob, len, msg, sizeof msg), NPGPE_OK);
        assert_string_equal(msg, "");
        free(blob);
        free(again);
        npgpe_destroy(g);
        npgpe_destroy(h);
    }
}


/* ---- the format document -------------------------------------------------- */

/* Where docs/checkpoint-format.md puts the k-th field called `name` in the
 * blob F was parsed from. */
static size_t field_at(const blob_format *F, const char *name, size_t k)
{
    const size_t at = blob_at(F, name, k);
    if (at < BLOB_HEADER)
        fail_msg("the format document has no field %s (occurrence %zu) in this blob", name, k);
    return at;
}
#define AT(name) field_at(&F, (name), 0)
#define AT_K(name, k) field_at(&F, (name), (k))

/* The fields the document lists for a blob's version cover its payload
 * exactly, and hold what the handle reports through the API. */
static void expect_document_describes(const unsigned char *blob, size_t len, const char *what, const npgpe *h)
{
    blob_format F;
    if (blob_format_parse(blob, len, &F) != 0)
        fail_msg("%s: the format document's listing of version %u does not cover the blob's %zu bytes "
                 "(it stops at %zu)", what, (unsigned)get_u32(blob + BLOB_VERSION), len, F.end);
    if (h) {
        assert_int_equal(blob_value(&F, "shape.dim"), npgpe_dim(h));
        assert_int_equal(blob_value(&F, "pending.in_use"), npgpe_pending(h));
        assert_int_equal(blob_value(&F, "iteration"), npgpe_iteration(h));
        double mu[MAXD];
        assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
        for (size_t i = 0; i < npgpe_dim(h); ++i)
            assert_true(get_f64(blob + AT("distribution.mu") + 8 * i) == mu[i]);
    }
    blob_format_free(&F);
}

static void test_the_format_document_describes_every_blob(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_CONFIGS; ++i) {
        npgpe *h;
        size_t len = 0;
        unsigned char *blob = saved_config(i, &h, &len);
        expect_document_describes(blob, len, configs[i].name, h);
        free(blob);
        npgpe_destroy(h);
    }
    /* Bounds, whose fields are present only once set. */
    npgpe *h = make(&configs[0]);
    const double lo[3] = {-2.0, -3.0, -4.0}, hi[3] = {2.0, 3.0, 4.0};
    assert_int_equal(npgpe_set_bounds(h, lo, hi), NPGPE_OK);
    size_t len = 0;
    unsigned char *blob = save(h, &len);
    expect_document_describes(blob, len, "bounds", NULL);
    blob_format F;
    assert_int_equal(blob_format_parse(blob, len, &F), 0);
    assert_true(get_f64(blob + AT("box.lower") + 8) == -3.0 && get_f64(blob + AT("box.upper") + 16) == 4.0);
    blob_format_free(&F);
    free(blob);
    npgpe_destroy(h);
    /* Version 1, with its own listing. */
    expect_document_describes(v1_blob_newton, sizeof v1_blob_newton, "version 1", NULL);
    expect_document_describes(v1_blob_newton_antithetic_regression,
                              sizeof v1_blob_newton_antithetic_regression, "version 1 regression", NULL);
    expect_document_describes(v2_blob_recommended, sizeof v2_blob_recommended, "version 2 recommended", NULL);
}

/* ---- refusals ------------------------------------------------------------ */

/* A blob mid-batch, with a told half of an antithetic pair and an open pair. */
static unsigned char *rich_blob(size_t *len, size_t config_index)
{
    in_flight fl;
    npgpe *h = make(&configs[config_index]);
    run_to_save_point(h, &configs[config_index], &fl);
    unsigned char *blob = save(h, len);
    npgpe_destroy(h);
    return blob;
}

static void expect_corrupt(const unsigned char *buf, size_t len, const char *what, const char *needle)
{
    npgpe *h = (npgpe *)&len; /* load must set it to NULL */
    const npgpe_status s = npgpe_load(&h, buf, len);
    if (s != NPGPE_ECORRUPT || h != NULL)
        fail_msg("%s: load gave %d (%s), handle %p", what, (int)s, npgpe_status_string(s), (void *)h);
    char msg[256] = "";
    assert_int_equal(npgpe_validate_checkpoint(buf, len, msg, sizeof msg), NPGPE_ECORRUPT);
    if (msg[0] == '\0')
        fail_msg("%s: no message", what);
    if (needle && !strstr(msg, needle))
        fail_msg("%s: message \"%s\" does not mention \"%s\"", what, msg, needle);
}

static void test_every_single_bit_flip_is_corrupt(void **state)
{
    (void)state;
    const size_t picks[] = {6, 10}; /* Newton antithetic; regression antithetic */
    for (size_t k = 0; k < 2; ++k) {
        size_t len = 0;
        unsigned char *blob = rich_blob(&len, picks[k]);
        char what[64];
        for (size_t bit = 0; bit < len * 8; ++bit) {
            blob[bit / 8] ^= (unsigned char)(1u << (bit % 8));
            snprintf(what, sizeof what, "bit %zu flipped", bit);
            expect_corrupt(blob, len, what, NULL);
            blob[bit / 8] ^= (unsigned char)(1u << (bit % 8));
        }
        free(blob);
    }
}

static void test_every_truncation_and_extension_is_corrupt(void **state)
{
    (void)state;
    size_t len = 0;
    unsigned char *blob = rich_blob(&len, 6);
    char what[64];
    for (size_t n = 0; n < len; ++n) {
        snprintf(what, sizeof what, "truncated to %zu bytes", n);
        expect_corrupt(blob, n, what, NULL);
    }
    unsigned char *longer = malloc(len + 8);
    assert_non_null(longer);
    memcpy(longer, blob, len);
    memset(longer + len, 0, 8);
    for (size_t extra = 1; extra <= 8; ++extra)
        expect_corrupt(longer, len + extra, "extended", "truncated or extended");
    free(longer);
    free(blob);
}

/* Blobs written by earlier libraries (data/vN_blobs.h, made by
 * make_blobs.c) load, and the handle continues as the one that wrote them
 * did. Version 1 (libnpgpe 1.0.0) keeps the paper's rule and same-sample
 * baselines: the samples of the saved batch are bit-identical, as is
 * everything before the next step; the steps after it agree to rounding,
 * since the eigensolver behind them changed since 1.0.0 (the samples are
 * mu + sigma z, so a difference in mu shows in theta at 1e-12 relative).
 * Version 2 was written by the library whose numerics this one keeps: the
 * whole continuation is bit-identical. */
static double blob_objective(const double *t)
{
    const double a = t[0] - 0.7, b = t[1] + 0.2;
    return 4.0 - a * a - 2.0 * b * b - 0.5 * a * b;
}

static void expect_continuation(const unsigned char *blob, size_t len, const double (*thetas)[V1_D],
                                const double *mean, double tolerance)
{
    npgpe *h = NULL;
    assert_int_equal(npgpe_load(&h, blob, len), NPGPE_OK);
    size_t steps = 0;
    double worst = 0;
    for (int k = 0; k < V1_AFTER; ++k) {
        double th[V1_D];
        uint64_t id;
        for (; npgpe_asks_left(h) == 0; ++steps)
            assert_int_equal(npgpe_step(h), NPGPE_OK);
        assert_int_equal(npgpe_sample(h, th, &id), NPGPE_OK);
        if (steps == 0 || tolerance == 0)
            assert_memory_equal(th, thetas[k], sizeof th);
        for (int i = 0; i < V1_D; ++i)
            worst = fmax(worst, fabs(th[i] - thetas[k][i]) / (1.0 + fabs(thetas[k][i])));
        assert_int_equal(npgpe_report_return(h, id, blob_objective(th)), NPGPE_OK);
    }
    while (npgpe_asks_left(h) == 0)
        assert_int_equal(npgpe_step(h), NPGPE_OK);
    double mu[V1_D];
    assert_int_equal(npgpe_get_mean(h, mu), NPGPE_OK);
    for (int i = 0; i < V1_D; ++i)
        worst = fmax(worst, fabs(mu[i] - mean[i]) / (1.0 + fabs(mean[i])));
    print_message("continuation after %zu steps: largest relative difference %.3g\n", steps, worst);
    assert_true(worst <= tolerance);
    if (tolerance == 0)
        assert_memory_equal(mu, mean, sizeof mu);
    npgpe_destroy(h);
}

static void test_version_1_blobs_load_and_continue_as_written(void **state)
{
    (void)state;
    expect_continuation(v1_blob_newton, sizeof v1_blob_newton, v1_thetas_newton, v1_mean_newton, 1e-12);
    expect_continuation(v1_blob_newton_antithetic_regression, sizeof v1_blob_newton_antithetic_regression,
                        v1_thetas_newton_antithetic_regression, v1_mean_newton_antithetic_regression, 1e-12);
}

static void test_version_2_blobs_load_and_continue_bit_identically(void **state)
{
    (void)state;
    _Static_assert(V2_D == V1_D && V2_AFTER == V1_AFTER, "one continuation for both versions");
    expect_continuation(v2_blob_newton, sizeof v2_blob_newton, v2_thetas_newton, v2_mean_newton, 0);
    expect_continuation(v2_blob_newton_antithetic_regression, sizeof v2_blob_newton_antithetic_regression,
                        v2_thetas_newton_antithetic_regression, v2_mean_newton_antithetic_regression, 0);
    expect_continuation(v2_blob_recommended, sizeof v2_blob_recommended, v2_thetas_recommended,
                        v2_mean_recommended, 0);
}

static void test_wrong_version_is_corrupt(void **state)
{
    (void)state;
    size_t len = 0;
    unsigned char *blob = rich_blob(&len, 5);
    const uint32_t versions[] = {0, 13, 14, 0x7fffffffu, 0xffffffffu}; /* 1 to 12 are read */
    for (size_t k = 0; k < 5; ++k) {
        put_u32(blob + BLOB_VERSION, versions[k]);
        fix_crc(blob, len);
        expect_corrupt(blob, len, "wrong version", "version");
    }
    free(blob);
}

static void test_foreign_blobs_are_corrupt(void **state)
{
    (void)state;
    unsigned char buf[4096];
    memset(buf, 0, sizeof buf);
    expect_corrupt(buf, sizeof buf, "zeros", "magic");
    expect_corrupt(buf, 0, "empty", NULL);
    for (size_t i = 0; i < sizeof buf; ++i)
        buf[i] = (unsigned char)(i * 2654435761u >> 13);
    expect_corrupt(buf, sizeof buf, "noise", "magic");
    const char text[] = "NPGPE is a library; this is not its checkpoint.";
    expect_corrupt((const unsigned char *)text, sizeof text, "text", NULL);
    const unsigned char png[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                 0, 0, 0, 1, 0, 0, 0, 1, 8, 6, 0, 0, 0};
    expect_corrupt(png, sizeof png, "png", "magic");
    /* The magic alone, with a valid checksum over nothing meaningful. */
    memset(buf, 0, 64);
    memcpy(buf, "NPGPE\r\n\x1a", 8);
    put_u32(buf + BLOB_VERSION, 1);
    put_u64(buf + BLOB_PAYLOAD_LEN, 64 - BLOB_HEADER - 4);
    fix_crc(buf, 64);
    expect_corrupt(buf, 64, "empty payload", NULL);
    npgpe *h = NULL;
    assert_int_equal(npgpe_load(&h, NULL, 10), NPGPE_EINVAL);
    assert_null(h);
    assert_int_equal(npgpe_load(NULL, buf, 64), NPGPE_EINVAL);
    char msg[8];
    assert_int_equal(npgpe_validate_checkpoint(NULL, 1, msg, sizeof msg), NPGPE_EINVAL);
    assert_true(msg[0] != '\0' && strlen(msg) < sizeof msg); /* truncated, terminated */
    assert_int_equal(npgpe_validate_checkpoint(NULL, 1, NULL, 0), NPGPE_EINVAL);
}

/* Fields each valid on its own, checksum recomputed: refused for being
 * inconsistent with the others or outside their domain. */
/* The blob of configuration i in *orig, parsed into *F, and a buffer of its
 * length to damage copies of it in. */
static unsigned char *damageable_blob(size_t i, unsigned char **orig, size_t *len, blob_format *F)
{
    *orig = rich_blob(len, i);
    unsigned char *b = malloc(*len);
    assert_non_null(b);
    assert_int_equal(blob_format_parse(*orig, *len, F), 0);
    return b;
}

static void release_blob(unsigned char *orig, unsigned char *b, blob_format *F)
{
    blob_format_free(F);
    free(b);
    free(orig);
}

static void test_consistent_checksum_but_inconsistent_fields_are_corrupt(void **state)
{
    (void)state;
    size_t len = 0;
    blob_format F;
    unsigned char *orig, *b = damageable_blob(6, &orig, &len, &F); /* Newton, antithetic, dim 3, batch 12 */
    assert_int_equal(blob_value(&F, "shape.dim"), 3);
    assert_true(blob_value(&F, "pending.in_use") >= 3);

#define MUTATE(what, needle, stmt)                                                                 \
    do {                                                                                           \
        memcpy(b, orig, len);                                                                      \
        stmt;                                                                                      \
        fix_crc(b, len);                                                                           \
        expect_corrupt(b, len, what, needle);                                                      \
    } while (0)

    MUTATE("method 3", "method", put_u32(b + AT("shape.method"), 3));
    MUTATE("method PGPE with Newton options", NULL, put_u32(b + AT("shape.method"), NPGPE_PGPE));
    MUTATE("dim 0", "dim", put_u64(b + AT("shape.dim"), 0));
    MUTATE("dim 2^40", "dim", put_u64(b + AT("shape.dim"), (uint64_t)1 << 40));
    MUTATE("dim 4", NULL, put_u64(b + AT("shape.dim"), 4));
    MUTATE("batch 1", NULL, put_u64(b + AT("shape.batch_size"), 1));
    MUTATE("batch 13 (odd, antithetic)", "even", put_u64(b + AT("shape.batch_size"), 13));
    MUTATE("batch 6 (fewer than asked)", NULL, put_u64(b + AT("shape.batch_size"), 6));
    MUTATE("max_pending 0", "max_pending", put_u64(b + AT("shape.max_pending"), 0));
    MUTATE("max_pending 2^25", "max_pending", put_u64(b + AT("shape.max_pending"), (uint64_t)1 << 25));
    MUTATE("Newton step size 2", "step size", put_f64(b + AT("options.step_size"), 2.0));
    MUTATE("step size NaN", "step size", put_f64(b + AT("options.step_size"), NAN));
    MUTATE("baseline 2", "baseline", b[AT("options.gradient_baseline")] = 2);
    MUTATE("flag 2", "flag", b[AT("options.double_sampling")] = 2);
    MUTATE("eigen floor 0", "floor", put_f64(b + AT("options.eigen_floor"), 0.0));
    MUTATE("eigen floor 2", "floor", put_f64(b + AT("options.eigen_floor"), 2.0));
    MUTATE("estimator 2", NULL, b[AT("options.estimator")] = 2);
    MUTATE("step control 3", NULL, b[AT("options.step_control")] = 3);
    MUTATE("candidate evaluations 0", "candidate", put_u64(b + AT("options.candidate_evaluations"), 0));
    MUTATE("mu NaN", "mean0", put_f64(b + AT("distribution.mu"), NAN));
    MUTATE("mu inf", "mean0", put_f64(b + AT("distribution.mu") + 8, INFINITY));
    MUTATE("mu 1e301", "mean0", put_f64(b + AT("distribution.mu"), 1e301));
    MUTATE("sigma 0", "sigma", put_f64(b + AT("distribution.sigma"), 0.0));
    MUTATE("sigma -1", "sigma", put_f64(b + AT("distribution.sigma") + 16, -1.0));
    MUTATE("sigma0 NaN", "sigma", put_f64(b + AT("sigma0"), NAN));
    MUTATE("asked beyond batch", NULL, put_u64(b + AT("asked"), 13));
    MUTATE("asked one more", NULL, put_u64(b + AT("asked"), get_u64(orig + AT("asked")) + 1));
    MUTATE("told one more", "told", put_u64(b + AT("told"), get_u64(orig + AT("told")) + 1));
    MUTATE("told one less", "told", put_u64(b + AT("told"), get_u64(orig + AT("told")) - 1));
    MUTATE("seq 0", "sequence", put_u64(b + AT("seq"), 0));
    MUTATE("seq one more", NULL, put_u64(b + AT("seq"), get_u64(orig + AT("seq")) + 1));
    MUTATE("seq 2^41", "sequence", put_u64(b + AT("seq"), (uint64_t)1 << 41));
    MUTATE("open pair beyond the table", NULL, put_u32(b + AT("open_pair"), 5000));
    MUTATE("open pair none with an open sample", "open", put_u32(b + AT("open_pair"), 0xffffffffu));
    MUTATE("phase 2", NULL, b[AT("phase")] = 2);
    MUTATE("phase 1 without step control", "step-length", b[AT("phase")] = 1);
    MUTATE("generator position 625", "generator", put_u32(b + AT("generator.mti"), 625));
    MUTATE("generator state zero", "generator", memset(b + AT("generator.mt"), 0, 624 * 4));
    MUTATE("in_use one more", NULL, put_u64(b + AT("pending.in_use"), blob_value(&F, "pending.in_use") + 1));
    MUTATE("in_use one less", NULL, put_u64(b + AT("pending.in_use"), blob_value(&F, "pending.in_use") - 1));
    MUTATE("pending slot out of order", "order", put_u32(b + AT_K("pending.slot", 1), get_u32(orig + AT_K("pending.slot", 0))));
    MUTATE("pending slot beyond capacity", NULL, put_u32(b + AT_K("pending.slot", 0), 12));
    MUTATE("pending id 0", "id", put_u64(b + AT_K("pending.id", 0), 0));
    MUTATE("pending id of another slot", "id", put_u64(b + AT_K("pending.id", 0), get_u64(orig + AT_K("pending.id", 1))));
    MUTATE("pending id of a later sample", "id",
           put_u64(b + AT_K("pending.id", 0), get_u64(orig + AT_K("pending.id", 0)) + ((uint64_t)100 << 24)));
    MUTATE("pending index changed", NULL, put_u64(b + AT_K("pending.index", 0), get_u64(orig + AT_K("pending.index", 0)) ^ 1));
    MUTATE("told flag flipped", NULL, b[AT_K("pending.told", 0)] ^= 1);
    MUTATE("told return NaN", NULL, {
        for (size_t k = 0; k < blob_value(&F, "pending.in_use"); ++k)
            if (b[AT_K("pending.told", k)])
                put_f64(b + AT_K("pending.ret", k), NAN);
    });
    MUTATE("partner changed", "partner", put_u32(b + AT_K("pending.partner", 0), get_u32(orig + AT_K("pending.partner", 0)) ^ 1));
    MUTATE("perturbation NaN", "perturbation", put_f64(b + AT_K("pending.z", 0), NAN));
    MUTATE("mirror not mirrored", NULL, put_f64(b + AT_K("pending.z", 1), get_f64(orig + AT_K("pending.z", 1)) * 0.5));
    MUTATE("free list run too long", "free", put_u64(b + AT("pending.free_run"), get_u64(orig + AT("pending.free_run")) + 1));
    MUTATE("gradient count changed", "sums", put_u64(b + AT("gradient.n"), get_u64(orig + AT("gradient.n")) + 1));
    MUTATE("gradient exponent negative", "sums", put_u32(b + AT("gradient.exponent"), 0xffffffffu));
    MUTATE("Hessian count changed", "sums", put_u64(b + AT("hessian.n"), get_u64(orig + AT("hessian.n")) ^ 1));
    MUTATE("Hessian sum inf", "sums", put_f64(b + AT("hessian.sum_wR"), INFINITY));
    release_blob(orig, b, &F);

    /* The ring's repeated candidates: a count of evaluations the library
     * cannot have written. */
    b = damageable_blob(CANDIDATE_MEANS, &orig, &len, &F);
    const size_t count = blob_value(&F, "ring.count");
    size_t repeated = 0;
    for (size_t k = 0; k < count; ++k)
        repeated += get_u64(orig + AT_K("ring.evaluations", k)) == 3;
    assert_true(repeated >= 2 && repeated < count); /* candidates beside single batch samples */
    MUTATE("ring evaluations 0", "evaluations", put_u64(b + AT_K("ring.evaluations", 0), 0));
    MUTATE("ring evaluations 2^21", "evaluations", put_u64(b + AT_K("ring.evaluations", count - 1), (uint64_t)1 << 21));
    release_blob(orig, b, &F);

    /* A batch of exact returns of a size no library asked. */
    b = damageable_blob(ONE_EXACT_SAMPLE, &orig, &len, &F);
    assert_int_equal(blob_value(&F, "exact_batch"), 1);
    MUTATE("exact batch 0", "exact", put_u64(b + AT("exact_batch"), 0));
    MUTATE("exact batch 3", "exact", put_u64(b + AT("exact_batch"), 3));
    MUTATE("exact shortenings 2", "shortened", put_u64(b + AT("exact_shortenings"), 2));
    MUTATE("line search shortened 7", "line search", put_u64(b + AT("line_search.shortened"), 7));
#undef MUTATE
    release_blob(orig, b, &F);
}

/* The blob an older library wrote of the same state: the current blob
 * without its fields from `first` on (the payload's last fields, those the
 * versions after `version` added), marked `version`. Returns its length. */
static size_t as_older_version(unsigned char *blob, size_t len, uint32_t version, const char *first)
{
    blob_format F;
    assert_int_equal(blob_format_parse(blob, len, &F), 0);
    const size_t at = AT(first);
    blob_format_free(&F);
    const size_t drop = len - 4 - at;
    memmove(blob + at, blob + len - 4, 4);
    put_u32(blob + BLOB_VERSION, version);
    put_u64(blob + BLOB_PAYLOAD_LEN, get_u64(blob + BLOB_PAYLOAD_LEN) - drop);
    fix_crc(blob, len - drop);
    return len - drop;
}

/* A blob of version 4 or before was written by a library that asked an
 * antithetic pair for each batch of exact returns: its handle goes on asking
 * pairs. The version-4 blob is the current one without the fields of
 * versions 5 on (exact_batch and after), as a version-4 library wrote the
 * same state; its batch holds one asked sample, which becomes the first of
 * a pair. */
static void test_version_4_blobs_go_on_asking_pairs_of_exact_returns(void **state)
{
    (void)state;
    const config *c = &configs[ONE_EXACT_SAMPLE];
    in_flight fl;
    npgpe *h = make(c);
    run_to_save_point(h, c, &fl);
    assert_int_equal(fl.n, 1);
    size_t len = 0;
    unsigned char *blob = save(h, &len);
    blob_format F;
    const size_t len4 = as_older_version(blob, len, 4, "exact_batch");
    expect_document_describes(blob, len4, "version 4", NULL);

    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, blob, len4), NPGPE_OK);
    assert_int_equal(npgpe_asks_left(h), 0);
    assert_int_equal(npgpe_asks_left(g), 1);
    double mu[MAXD], mirror[MAXD];
    uint64_t id = 0;
    assert_int_equal(npgpe_get_mean(g, mu), NPGPE_OK);
    assert_int_equal(npgpe_sample(g, mirror, &id), NPGPE_OK);
    for (size_t i = 0; i < c->dim; ++i) /* mu - sigma z against mu + sigma z */
        assert_true(fabs((mirror[i] - mu[i]) + (fl.f[0].theta[i] - mu[i])) <= 1e-15 * (1.0 + fabs(mu[i])));
    assert_int_equal(npgpe_report_return(g, fl.f[0].id, objective(fl.f[0].theta, c->dim)), NPGPE_OK);
    assert_int_equal(npgpe_report_return(g, id, objective(mirror, c->dim)), NPGPE_OK);
    fl.n = 0;
    /* The batches that follow are pairs, in this handle and in its own
     * checkpoint (exact_batch 2). */
    size_t batches = 0;
    for (size_t p = 0; p < FOLLOWING_PHASES; ++p) {
        const size_t iteration = npgpe_iteration(g);
        finish_phase(g, c, &fl, NULL);
        if (npgpe_iteration(g) != iteration) {
            assert_int_equal(npgpe_asks_left(g), 2);
            ++batches;
        }
    }
    assert_true(batches >= 3);
    free(blob);
    blob = save(g, &len);
    npgpe *k = NULL;
    assert_int_equal(npgpe_load(&k, blob, len), NPGPE_OK);
    assert_int_equal(npgpe_asks_left(k), npgpe_asks_left(g));
    assert_int_equal(blob_format_parse(blob, len, &F), 0);
    assert_int_equal(blob_value(&F, "exact_batch"), 2);
    blob_format_free(&F);
    free(blob);
    npgpe_destroy(k);
    npgpe_destroy(g);
    npgpe_destroy(h);
}

typedef struct {
    const char *name;
    uint64_t value;
} field_value;

/* The blob of configs[ci] holds the `n_now` fields of `now`; as a blob of
 * `version` (without its fields from `first` on, len - drop bytes) the
 * document describes it, it loads, its handle asks what the saving handle
 * asks, and its own blob holds the `n_then` fields of `then`: what the
 * older library did. */
static void expect_older_blob_keeps_its_rules(size_t ci, uint32_t version, const char *first, size_t drop,
                                              const field_value *now, size_t n_now,
                                              const field_value *then, size_t n_then)
{
    npgpe *h = NULL;
    size_t len = 0;
    unsigned char *blob = saved_config(ci, &h, &len);
    blob_format F;
    assert_int_equal(blob_format_parse(blob, len, &F), 0);
    for (size_t k = 0; k < n_now; ++k)
        assert_int_equal(blob_value(&F, now[k].name), now[k].value);
    blob_format_free(&F);
    const size_t older = as_older_version(blob, len, version, first);
    if (drop)
        assert_int_equal(older, len - drop);
    char what[32];
    snprintf(what, sizeof what, "version %u", (unsigned)version);
    expect_document_describes(blob, older, what, h);

    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, blob, older), NPGPE_OK);
    assert_int_equal(npgpe_asks_left(g), npgpe_asks_left(h));
    free(blob);
    blob = save(g, &len);
    assert_int_equal(blob_format_parse(blob, len, &F), 0);
    for (size_t k = 0; k < n_then; ++k)
        assert_int_equal(blob_value(&F, then[k].name), then[k].value);
    blob_format_free(&F);
    free(blob);
    npgpe_destroy(g);
    npgpe_destroy(h);
}

/* A blob of version 5 or before was written by a library whose line search
 * shortened a failed step for exact returns down to the smallest step, and
 * whose sigma adaptation narrowed sigma after a batch without information:
 * its handle goes on doing both (exact_shortenings 0, no limit;
 * uninformed_widening 0), where a new handle rejects the step after one
 * shortened step has failed (1) and widens sigma under noise (1). The
 * version-5 blob is the current one without the fields of version 6. */
static void test_version_5_blobs_keep_their_librarys_search_and_sigma_rules(void **state)
{
    (void)state;
    const field_value now[] = {{"exact_shortenings", 1}, {"uninformed_widening", 1}};
    const field_value then[] = {{"exact_shortenings", 0}, {"line_search.shortened", 0}, {"uninformed_widening", 0}};
    expect_older_blob_keeps_its_rules(ONE_EXACT_SAMPLE, 5, "exact_shortenings", 0, now, 2, then, 3);
}

/* A blob of version 6 or before was written by a library without sigma
 * shaping: its handle loads with the option off (adapting sigma as that
 * library did), where the current blob of the same state keeps it on. The
 * version-6 blob is the current one without the fields of versions 7 and 8:
 * options.sigma_shape, and the average of the means. */
static void test_version_6_blobs_load_without_sigma_shaping(void **state)
{
    (void)state;
    npgpe *h = NULL;
    size_t len = 0;
    unsigned char *blob = saved_config(SIGMA_SHAPING, &h, &len);
    double on = -1.0;
    npgpe *k = NULL;
    assert_int_equal(npgpe_load(&k, blob, len), NPGPE_OK);
    assert_int_equal(npgpe_get_option(k, NPGPE_OPTION_SIGMA_SHAPE, &on), NPGPE_OK);
    assert_true(on == 1.0);
    npgpe_destroy(k);

    const size_t len7 = as_older_version(blob, len, 7, "average.budget");
    const size_t len6 = as_older_version(blob, len7, 6, "options.sigma_shape");
    assert_int_equal(len6, len7 - 1); /* one flag byte */
    expect_document_describes(blob, len6, "version 6", h);
    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, blob, len6), NPGPE_OK);
    assert_int_equal(npgpe_get_option(g, NPGPE_OPTION_SIGMA_SHAPE, &on), NPGPE_OK);
    assert_true(on == 0.0);
    assert_int_equal(npgpe_asks_left(g), npgpe_asks_left(h));
    free(blob);
    npgpe_destroy(g);
    npgpe_destroy(h);
}

/* The bytes of version 10's windows of the average mean without a budget:
 * next_start and the number of windows, then three windows of a start, a
 * count and a mean. */
static size_t window_bytes(size_t dim)
{
    return 8 + 8 + 3 * (8 + 8 + 8 * dim);
}

/* The bytes of version 11's stages of the restarted search: a flag, the
 * iterations since the stage began, the best return then and its level. */
enum { STAGE_BYTES = 1 + 8 + 8 + 8 };

/* The bytes of version 12's flag of the move to the best sample, and of
 * every field after version 10's windows. */
enum { BEST_BYTES = 1, AFTER_WINDOW_BYTES = STAGE_BYTES + BEST_BYTES };

/* A blob of version 7 holds no average of the means (version 8: its budget,
 * count and mean, 16 + 8 dim bytes, followed by version 9's two flag
 * bytes, version 10's windows, version 11's stages and version 12's flag,
 * the last fields): it loads, the handle has averaged none, so that
 * npgpe_get_average_mean writes the mean, and it asks what the handle that
 * saved the blob asks. (An average under way
 * resumes from a version-8 blob: tests/core/test_average_mean.c.) */
static void test_version_7_blobs_load_without_an_average(void **state)
{
    (void)state;
    const size_t i = SIGMA_SHAPING;
    npgpe *h = NULL;
    size_t len = 0;
    unsigned char *blob = saved_config(i, &h, &len);
    const size_t len7 = as_older_version(blob, len, 7, "average.budget");
    assert_int_equal(len7, len - 16 - 8 * configs[i].dim - 2 - window_bytes(configs[i].dim) - AFTER_WINDOW_BYTES);
    expect_document_describes(blob, len7, "version 7", h);
    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, blob, len7), NPGPE_OK);
    double mean[MAXD], average[MAXD];
    assert_int_equal(npgpe_get_mean(g, mean), NPGPE_OK);
    assert_int_equal(npgpe_get_average_mean(g, average), NPGPE_OK);
    assert_memory_equal(mean, average, configs[i].dim * sizeof(double));
    assert_int_equal(npgpe_asks_left(g), npgpe_asks_left(h));
    free(blob);
    npgpe_destroy(g);
    npgpe_destroy(h);
}

/* A blob of version 8 or before was written by a library whose sigma
 * adaptation never restarted a stalled search (core/stall_restart.hpp): its
 * handle loads with the restart off and asks what the handle that saved the
 * blob asks, where the current blob of the same state has it on. The
 * version-8 blob is the current one without version 9's two flags,
 * version 10's windows, version 11's stages and version 12's flag. */
static void test_version_8_blobs_load_without_the_stall_restart(void **state)
{
    (void)state;
    const size_t ci = ONE_EXACT_SAMPLE;
    const field_value now[] = {{"restart.enabled", 1}, {"restart.restarted", 0}};
    const field_value then[] = {{"restart.enabled", 0}, {"restart.restarted", 0}};
    expect_older_blob_keeps_its_rules(ci, 8, "restart.enabled", 2 + window_bytes(configs[ci].dim) + AFTER_WINDOW_BYTES, now, 2,
                                      then, 2);
}

/* A blob of version 9 or before was written by a library whose average
 * mean had no windows without a budget: its handle loads with every window
 * unused and the next one starting at the first grid point (4, 5, 6, 7, 8,
 * 10, ...: g + g / 4, computed here) after the returns it has told, where
 * the current blob of the same state holds the windows it has averaged. The
 * version-9 blob is the current one without version 10's windows,
 * version 11's stages and version 12's flag. */
static void test_version_9_blobs_load_without_the_windows_of_no_budget(void **state)
{
    (void)state;
    const size_t ci = ONE_EXACT_SAMPLE;
    npgpe *h = NULL;
    size_t len = 0;
    unsigned char *blob = saved_config(ci, &h, &len);
    const uint64_t told = npgpe_evaluations(h);
    uint64_t next = 4;
    while (next <= told)
        next += next / 4;
    assert_true(told >= 4); /* the saving handle has started a window */
    free(blob);
    npgpe_destroy(h);
    const field_value now[] = {{"average.next_start", next}, {"average.windows", 3}};
    const field_value then[] = {{"average.next_start", next}, {"average.window_start", 0},
                                {"average.window_count", 0}};
    expect_older_blob_keeps_its_rules(ci, 9, "average.next_start", window_bytes(configs[ci].dim) + AFTER_WINDOW_BYTES, now, 2,
                                      then, 3);
}

/* A blob of version 10 or before was written by a library whose restarted
 * search had no stages (core/stall_restart.hpp): after a restart it left
 * sigma where the restart put it. Its handle loads with the stages off and
 * asks what the handle that saved the blob asks, where the current blob of
 * the same state has them on, at level 1 (sigma0) before any restart. The
 * version-10 blob is the current one without the fields of versions 11
 * and 12. */
static void test_version_10_blobs_load_without_the_stages_of_a_restart(void **state)
{
    (void)state;
    const size_t ci = ONE_EXACT_SAMPLE;
    const field_value now[] = {{"restart.stages", 1}, {"restart.restarted", 0}};
    const field_value then[] = {{"restart.stages", 0}, {"restart.restarted", 0}};
    expect_older_blob_keeps_its_rules(ci, 10, "restart.stages", AFTER_WINDOW_BYTES, now, 2, then, 2);
}

/* A blob of version 11 or before was written by a library whose restarted
 * search moved the mean by its steps only: its handle loads with the move
 * to the best sample off and asks what the handle that saved the blob asks,
 * where the current blob of the same state has it on. The version-11 blob
 * is the current one without version 12's flag. */
static void test_version_11_blobs_load_without_the_move_to_the_best_sample(void **state)
{
    (void)state;
    const size_t ci = ONE_EXACT_SAMPLE;
    const field_value now[] = {{"restart.to_best", 1}, {"restart.stages", 1}};
    const field_value then[] = {{"restart.to_best", 0}, {"restart.stages", 1}};
    expect_older_blob_keeps_its_rules(ci, 11, "restart.to_best", BEST_BYTES, now, 2, then, 2);
}

/* Every byte set to 0x00, 0xff and incremented, checksum recomputed: load
 * refuses it or builds a handle that works, saves and loads again. */
static void test_mutated_blobs_with_valid_checksums_never_break_a_handle(void **state)
{
    (void)state;
    const size_t picks[] = {6, 11, 13};
    for (size_t k = 0; k < 3; ++k) {
        size_t len = 0;
        unsigned char *orig = rich_blob(&len, picks[k]);
        unsigned char *b = malloc(len);
        assert_non_null(b);
        blob_format F;
        assert_int_equal(blob_format_parse(orig, len, &F), 0);
        const size_t mt = AT("generator.mt"), mt_end = mt + 624 * 4;
        blob_format_free(&F);
        for (size_t i = BLOB_HEADER; i + 4 < len; ++i) {
            if (i >= mt && i < mt_end && i % 29 != 0)
                continue; /* the generator words: a sample of them */
            for (int m = 0; m < 3; ++m) {
                memcpy(b, orig, len);
                b[i] = m == 0 ? 0x00 : m == 1 ? 0xff : (unsigned char)(b[i] + 1);
                if (b[i] == orig[i])
                    continue;
                fix_crc(b, len);
                npgpe *h = NULL;
                const npgpe_status s = npgpe_load(&h, b, len);
                if (s != NPGPE_OK) {
                    assert_int_equal(s, NPGPE_ECORRUPT);
                    assert_null(h);
                    continue;
                }
                /* Accepted: a state the engine can be in. It must run. */
                size_t n = 0;
                unsigned char *again = save(h, &n);
                npgpe *g = NULL;
                assert_int_equal(npgpe_load(&g, again, n), NPGPE_OK);
                double theta[MAXD];
                uint64_t id;
                for (int asks = 0; asks < 64 && npgpe_asks_left(g) > 0; ++asks) {
                    if (npgpe_sample(g, theta, &id) != NPGPE_OK)
                        break; /* e.g. a table full of samples never told */
                    assert_int_equal(npgpe_report_return(g, id, 1.0 + theta[0]), NPGPE_OK);
                }
                const npgpe_status st = npgpe_step(g);
                assert_true(st == NPGPE_OK || st == NPGPE_ENUMERIC || st == NPGPE_ESTATE);
                free(again);
                npgpe_destroy(g);
                npgpe_destroy(h);
            }
        }
        free(b);
        free(orig);
    }
}

/* A handle whose sequence numbers are nearly used up (seq is in every id's
 * bits above its 24-bit slot, 2^40 - 1 at most): it asks its last id, then
 * refuses to ask more instead of handing out an id that wrapped, and saves
 * and loads as ever. Such a blob no host could write in practice (a trillion
 * asks), but it is a state the engine can reach, and the fuzzer made one. */
static void test_a_handle_asks_no_more_once_its_ids_are_used_up(void **state)
{
    (void)state;
    const uint64_t last_seq = ((uint64_t)1 << 40) - 1;
    npgpe *h = make(&configs[0]);
    size_t len = 0;
    unsigned char *b = save(h, &len);
    npgpe_destroy(h);
    blob_format F;
    assert_int_equal(blob_format_parse(b, len, &F), 0);
    assert_int_equal(get_u64(b + AT("seq")), 1);
    put_u64(b + AT("seq"), last_seq);
    blob_format_free(&F);
    fix_crc(b, len);

    h = NULL;
    assert_int_equal(npgpe_load(&h, b, len), NPGPE_OK);
    double theta[2 * MAXD];
    uint64_t id = 0, ids[2];
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_OK);
    assert_true(id != 0 && id >> 24 == last_seq);
    assert_int_equal(npgpe_report_return(h, id, 1.0), NPGPE_OK);
    const size_t left = npgpe_asks_left(h);
    assert_true(left > 0); /* the batch wants more */
    assert_int_equal(npgpe_sample(h, theta, &id), NPGPE_ESTATE);
    assert_non_null(strstr(npgpe_last_error(h), "ids"));
    assert_int_equal(npgpe_sample_batch(h, 2, theta, ids), NPGPE_ESTATE);
    assert_int_equal(npgpe_asks_left(h), left); /* nothing changed */
    assert_int_equal(npgpe_pending(h), 0);

    /* Its blob loads, and the loaded handle refuses in the same way. */
    size_t n = 0;
    unsigned char *again = save(h, &n);
    npgpe *g = NULL;
    assert_int_equal(npgpe_load(&g, again, n), NPGPE_OK);
    assert_int_equal(npgpe_sample(g, theta, &id), NPGPE_ESTATE);
    npgpe_destroy(g);
    free(again);
    npgpe_destroy(h);

    /* A sequence number past the last id's is no state at all. */
    assert_int_equal(blob_format_parse(b, len, &F), 0);
    put_u64(b + AT("seq"), last_seq + 2);
    blob_format_free(&F);
    fix_crc(b, len);
    expect_corrupt(b, len, "seq 2^40 + 1", "sequence");
    free(b);
}

static void test_save_size_query_and_small_buffers(void **state)
{
    (void)state;
    size_t len = 0;
    unsigned char *blob = rich_blob(&len, 0);
    npgpe *h = NULL;
    assert_int_equal(npgpe_load(&h, blob, len), NPGPE_OK);
    size_t needed = 0;
    assert_int_equal(npgpe_save(h, NULL, 0, &needed), NPGPE_OK);
    assert_int_equal(needed, len);
    assert_int_equal(npgpe_save(h, NULL, 12345, NULL), NPGPE_EINVAL);
    assert_true(npgpe_last_error(h)[0] != '\0');
    unsigned char *small = malloc(len);
    assert_non_null(small);
    memset(small, 0xa5, len);
    needed = 0;
    assert_int_equal(npgpe_save(h, small, len - 1, &needed), NPGPE_EINVAL);
    assert_int_equal(needed, len); /* still told what it needs */
    assert_true(strstr(npgpe_last_error(h), "too small") != NULL);
    for (size_t i = 0; i < len; ++i)
        assert_int_equal(small[i], 0xa5); /* untouched */
    assert_int_equal(npgpe_save(h, small, len, NULL), NPGPE_OK);
    assert_string_equal(npgpe_last_error(h), "");
    assert_memory_equal(small, blob, len);
    assert_int_equal(npgpe_save(NULL, small, len, &needed), NPGPE_EINVAL);
    free(small);
    free(blob);
    npgpe_destroy(h);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--resume") == 0)
        return resume_main(argc, argv);
    if (argv[0] && strchr(argv[0], '/'))
        self_path = argv[0];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_resumed_run_continues_bit_identically_in_a_new_process),
        cmocka_unit_test(test_load_then_save_gives_the_same_blob),
        cmocka_unit_test(test_save_size_query_and_small_buffers),
        cmocka_unit_test(test_every_single_bit_flip_is_corrupt),
        cmocka_unit_test(test_every_truncation_and_extension_is_corrupt),
        cmocka_unit_test(test_version_1_blobs_load_and_continue_as_written),
        cmocka_unit_test(test_version_2_blobs_load_and_continue_bit_identically),
        cmocka_unit_test(test_the_format_document_describes_every_blob),
        cmocka_unit_test(test_version_4_blobs_go_on_asking_pairs_of_exact_returns),
        cmocka_unit_test(test_version_5_blobs_keep_their_librarys_search_and_sigma_rules),
        cmocka_unit_test(test_version_6_blobs_load_without_sigma_shaping),
        cmocka_unit_test(test_version_7_blobs_load_without_an_average),
        cmocka_unit_test(test_version_8_blobs_load_without_the_stall_restart),
        cmocka_unit_test(test_version_9_blobs_load_without_the_windows_of_no_budget),
        cmocka_unit_test(test_version_10_blobs_load_without_the_stages_of_a_restart),
        cmocka_unit_test(test_version_11_blobs_load_without_the_move_to_the_best_sample),
        cmocka_unit_test(test_wrong_version_is_corrupt),
        cmocka_unit_test(test_foreign_blobs_are_corrupt),
        cmocka_unit_test(test_consistent_checksum_but_inconsistent_fields_are_corrupt),
        cmocka_unit_test(test_mutated_blobs_with_valid_checksums_never_break_a_handle),
        cmocka_unit_test(test_a_handle_asks_no_more_once_its_ids_are_used_up),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
