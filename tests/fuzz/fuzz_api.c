/* libFuzzer target: the input is a program of API calls with arbitrary
 * arguments on up to three handles. Besides the sanitizers' findings it
 * traps on a broken contract:
 *  - a status outside the enum, or NPGPE_EINTERNAL;
 *  - a failed call on a handle that changed it (its checkpoint blob before and
 *    after differ), or left no message; a successful one that left a message;
 *  - a mean outside [-1e300, 1e300] or not finite, a sigma outside
 *    [1e-50, 1e50], a non-finite theta;
 *  - a checkpoint that does not load, or loads into a different blob.
 * Sizes stay small (dim <= 6 but for refused ones) so that every allocation is
 * one the library legitimately makes.
 *
 * An operation is one byte: its value modulo 25, or for the bytes 250 and up
 * the later operations (npgpe_set_option on every option, the stop criteria,
 * the bounds, npgpe_create_recommended), so that older inputs of the corpus
 * keep their meaning. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "../reliability/blob_layout.h"

#define HANDLES 3
#define MAXD 6
#define KEEP 64
#define BLOB_CAP (1 << 16)

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond))                                                                               \
            __builtin_trap();                                                                      \
    } while (0)

typedef struct {
    const uint8_t *p;
    size_t n;
} input;

static uint8_t u8(input *in)
{
    if (in->n == 0)
        return 0;
    --in->n;
    return *in->p++;
}

static uint64_t u64(input *in)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v = v << 8 | u8(in);
    return v;
}

static double f64(input *in)
{
    static const double table[] = {0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 3.0, 0.1, 1e-6, 1e-3, 0.3,
                                   1e-300, -1e-300, 1e300, -1e300, 1e308, -1e308, 1.7976931348623157e308,
                                   -1.7976931348623157e308, 2.2250738585072014e-308, 5e-324, 1e-50,
                                   1e50, 1e-51, 1e51, 1e150, 1e-150, 1.0000000000000002, 0.9999999999999999,
                                   NAN, INFINITY, -INFINITY, 1e300 * 1.0000001, 42.0, -7.5, 1e20};
    const uint8_t k = u8(in);
    if (k < 224)
        return table[k % (sizeof table / sizeof *table)];
    const uint64_t bits = u64(in);
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static size_t pick(input *in, const size_t *values, size_t n) { return values[u8(in) % n]; }

typedef struct {
    npgpe *h;
    size_t dim;
    uint64_t ids[KEEP];
    double thetas[KEEP][MAXD];
    size_t n_ids;
} slot;

static slot slots[HANDLES];
static unsigned char before[BLOB_CAP], after[BLOB_CAP];
static double big_mu[4097], big_sigma[4097];

static void keep_id(slot *s, uint64_t id, const double *theta)
{
    const size_t k = s->n_ids++ % KEEP;
    s->ids[k] = id;
    memcpy(s->thetas[k], theta, s->dim * sizeof(double));
}

static int valid_status(npgpe_status s)
{
    return s == NPGPE_OK || s == NPGPE_EINVAL || s == NPGPE_ESTATE || s == NPGPE_ENOMEM ||
           s == NPGPE_ENUMERIC || s == NPGPE_EUNKNOWN_ID || s == NPGPE_ECORRUPT;
}

/* The handle's blob; 0 while its options do not fit together, which the
 * next batch start refuses and so does npgpe_save (no load would take the
 * blob): the handle is then between batches, with nothing pending. */
static size_t snapshot(const npgpe *h, unsigned char *buf)
{
    size_t n = 0;
    const npgpe_status st = npgpe_save(h, buf, BLOB_CAP, &n);
    CHECK(st == NPGPE_OK || (st == NPGPE_EINVAL && n <= BLOB_CAP && npgpe_pending(h) == 0));
    return st == NPGPE_OK ? n : 0;
}

/* What a handle shows of itself when it cannot be saved: its options, the
 * asks left and the samples pending. */
#define OPTIONS (NPGPE_OPTION_SIGMA_SHAPE + 1) /* the last option of npgpe.h */
#define SHOWN (OPTIONS + 2)
static void shown(const npgpe *h, double *out)
{
    for (int o = 0; o < OPTIONS; ++o)
        CHECK(npgpe_get_option(h, (npgpe_option)o, &out[o]) == NPGPE_OK);
    out[SHOWN - 2] = (double)npgpe_asks_left(h);
    out[SHOWN - 1] = (double)npgpe_pending(h);
}

static double objective(const double *theta, size_t dim)
{
    double q = 0.0;
    for (size_t i = 0; i < dim; ++i)
        q += (theta[i] - 0.5 * (double)i) * (theta[i] - 0.5 * (double)i);
    return q < 1e300 ? 4.0 - q / (1.0 + q / 100.0) : -96.0; /* bounded, whatever theta */
}

static void check_handle(const slot *s)
{
    double v[MAXD];
    CHECK(npgpe_dim(s->h) == s->dim);
    CHECK(npgpe_get_mean(s->h, v) == NPGPE_OK);
    for (size_t i = 0; i < s->dim; ++i)
        CHECK(isfinite(v[i]) && fabs(v[i]) <= 1e300);
    CHECK(npgpe_get_sigma(s->h, v) == NPGPE_OK);
    for (size_t i = 0; i < s->dim; ++i)
        CHECK(v[i] >= 1e-50 && v[i] <= 1e50);
    CHECK(npgpe_get_average_mean(s->h, v) == NPGPE_OK); /* an average of finite means */
    for (size_t i = 0; i < s->dim; ++i)
        CHECK(isfinite(v[i]) && fabs(v[i]) <= 1e300);
}

/* Save, load into a new handle, save again: the same bytes. */
static void round_trip(slot *s)
{
    const size_t n = snapshot(s->h, before);
    if (n == 0)
        return;
    npgpe *g = NULL;
    CHECK(npgpe_load(&g, before, n) == NPGPE_OK && g);
    CHECK(snapshot(g, after) == n && memcmp(before, after, n) == 0);
    npgpe_destroy(s->h);
    s->h = g;
}

static void create(slot *s, input *in, int recommended)
{
    static const size_t dims[] = {1, 1, 2, 2, 3, 3, 4, 5, 6, 0, 4097, SIZE_MAX};
    static const size_t batches[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 20, 24, 28, 32, 40, 64, 1000, 1u << 20};
    npgpe_method m = (npgpe_method)(u8(in) % 4);
    if (u8(in) == 0xff)
        m = (npgpe_method)-1;
    size_t dim = pick(in, dims, sizeof dims / sizeof *dims);
    if (dim == 4097 && (m != NPGPE_NEWTON || recommended))
        dim = MAXD; /* PGPE would take it, and then every sample costs 4097 draws */
    const size_t batch = pick(in, batches, sizeof batches / sizeof *batches);
    const uint8_t mode = u8(in);
    double *mu = big_mu, *sigma = big_sigma;
    for (size_t i = 0; i < 4097; ++i)
        mu[i] = 0.0, sigma[i] = 0.25;
    for (size_t i = 0; i < dim && i < MAXD; ++i) {
        mu[i] = (mode & 1) ? f64(in) : 0.1 * (double)(u8(in) % 21) - 1.0;
        sigma[i] = (mode & 2) ? f64(in) : 0.05 * (double)(u8(in) % 20 + 1);
    }
    npgpe *h = (npgpe *)s;
    const npgpe_status st =
        recommended ? npgpe_create_recommended(mode & 4 ? NULL : &h, dim, mode & 8 ? NULL : mu,
                                               mode & 16 ? NULL : sigma, u64(in))
                    : npgpe_create(mode & 4 ? NULL : &h, m, dim, mode & 8 ? NULL : mu,
                                   mode & 16 ? NULL : sigma, batch, u64(in));
    CHECK(valid_status(st));
    if (mode & 4) {
        CHECK(st == NPGPE_EINVAL);
        return;
    }
    if (st != NPGPE_OK) {
        CHECK(h == NULL);
        return;
    }
    CHECK(h != NULL && dim <= MAXD);
    npgpe_destroy(s->h);
    s->h = h;
    s->dim = dim;
    s->n_ids = 0;
}

/* One call on an existing handle; returns its status. */
static npgpe_status call(slot *s, input *in, uint8_t op)
{
    npgpe *h = s->h;
    double v[MAXD * MAXD * 8], b1, b2;
    uint64_t ids[KEEP];
    size_t n;
    int flag;
    unsigned flags;
    static const size_t pendings[] = {0, 1, 2, 3, 4, 5, 6, 8, 12, 16, 64, 4096, (1u << 24) + 1, SIZE_MAX};
    static const size_t candidates[] = {0, 1, 2, 3, 5, 1u << 20, (1u << 20) + 1, SIZE_MAX};
    switch (op) {
    case 2: return npgpe_set_step_size(h, f64(in));
    case 3: return npgpe_set_gradient_baseline(h, (npgpe_baseline)((int)(u8(in) % 4) - 1));
    case 4: return npgpe_set_hessian_baseline(h, (npgpe_baseline)((int)(u8(in) % 4) - 1));
    case 5: return npgpe_set_double_sampling(h, u8(in) & 1);
    case 6: return npgpe_set_antithetic(h, u8(in) & 1);
    case 7: return npgpe_set_max_pending(h, pick(in, pendings, sizeof pendings / sizeof *pendings));
    case 8: return npgpe_set_eigen_floor(h, f64(in));
    case 9: return npgpe_set_estimator(h, (npgpe_estimator)((int)(u8(in) % 4) - 1));
    case 10: return npgpe_set_step_control(h, (npgpe_step_control)((int)(u8(in) % 5) - 1));
    case 11: return npgpe_set_candidate_evaluations(h, pick(in, candidates, sizeof candidates / sizeof *candidates));
    case 12: return npgpe_set_sigma_adaptation(h, u8(in) & 1);
    case 13: {
        uint64_t id = 0;
        const uint8_t mode = u8(in);
        const npgpe_status st = npgpe_sample(h, mode == 1 ? NULL : v, mode == 2 ? NULL : &id);
        if (st == NPGPE_OK) {
            for (size_t i = 0; i < s->dim; ++i)
                CHECK(isfinite(v[i]));
            keep_id(s, id, v);
        }
        return st;
    }
    case 14: {
        size_t k = u8(in) % 9;
        if (k * s->dim > sizeof v / sizeof *v)
            k = 1;
        const npgpe_status st = npgpe_sample_batch(h, k, v, ids);
        if (st == NPGPE_OK)
            for (size_t j = 0; j < k; ++j) {
                for (size_t i = 0; i < s->dim; ++i)
                    CHECK(isfinite(v[j * s->dim + i]));
                keep_id(s, ids[j], v + j * s->dim);
            }
        return st;
    }
    case 15: {
        const uint8_t mode = u8(in);
        uint64_t id;
        double r;
        if (mode < 200 && s->n_ids > 0) {
            const size_t k = (size_t)u8(in) % (s->n_ids < KEEP ? s->n_ids : KEEP);
            id = s->ids[k];
            r = mode < 150 ? objective(s->thetas[k], s->dim) : f64(in);
        } else {
            id = u64(in);
            r = f64(in);
        }
        return npgpe_report_return(h, id, r);
    }
    case 16: {
        const size_t k = u8(in) % 9;
        double rets[8];
        for (size_t j = 0; j < k; ++j) {
            const size_t pickd = s->n_ids ? (size_t)u8(in) % (s->n_ids < KEEP ? s->n_ids : KEEP) : 0;
            ids[j] = s->n_ids ? s->ids[pickd] : u64(in);
            rets[j] = (u8(in) & 3) ? (s->n_ids ? objective(s->thetas[pickd], s->dim) : 1.0) : f64(in);
        }
        return npgpe_report_batch(h, k, k && (u8(in) == 7) ? NULL : ids, rets);
    }
    case 17: return npgpe_step(h);
    case 18: return npgpe_discard_batch(h);
    case 19: {
        const uint8_t mode = u8(in);
        npgpe_status t;
        /* Each getter: a valid status, and a message exactly when it fails. */
#define GET(x)                                                                                     \
        do {                                                                                       \
            t = (x);                                                                               \
            CHECK(valid_status(t) && t != NPGPE_EINTERNAL);                                        \
            CHECK((t != NPGPE_OK) == (npgpe_last_error(h)[0] != '\0'));                            \
        } while (0)
        GET(npgpe_get_mean(h, mode & 1 ? NULL : v));
        GET(npgpe_get_sigma(h, mode & 2 ? NULL : v));
        GET(npgpe_get_gradient(h, mode & 4 ? NULL : v));
        GET(npgpe_get_hessian(h, mode & 8 ? NULL : v));
        GET(npgpe_get_baselines(h, mode & 16 ? NULL : &b1, mode & 32 ? NULL : &b2));
        GET(npgpe_get_hessian_modified(h, mode & 64 ? NULL : &flag));
        GET(npgpe_get_step_flags(h, mode & 128 ? NULL : &flags));
        GET(npgpe_get_average_mean(h, mode & 1 ? NULL : v));
        GET(npgpe_get_step_length(h, &b1)); /* last: it succeeds, and clears the message */
#undef GET
        (void)npgpe_iteration(h);
        (void)npgpe_batch_size(h);
        (void)npgpe_pending(h);
        (void)npgpe_asks_left(h);
        return NPGPE_OK; /* the last getter succeeded */
    }
    case 250: { /* any option by number, one past the last included */
        static const double values[] = {0, 1, 2, 3, 4, 5, 6, 8, 10, 21, 28, 100, 1000, 50000, 1u << 20, 1u << 30};
        const npgpe_option o = (npgpe_option)(u8(in) % (OPTIONS + 1));
        const uint8_t mode = u8(in);
        return npgpe_set_option(h, o, mode & 1 ? f64(in) : values[mode / 2 % (sizeof values / sizeof *values)]);
    }
    case 251: {
        static const uint64_t evaluations[] = {0, 1, 2, 10, 100, 1000, UINT64_MAX};
        switch (u8(in) % 4) {
        case 0: return npgpe_set_max_evaluations(h, evaluations[u8(in) % (sizeof evaluations / sizeof *evaluations)]);
        case 1: return npgpe_set_target_return(h, f64(in));
        case 2: return npgpe_set_xtol(h, f64(in));
        default: return npgpe_set_no_progress_iterations(h, pick(in, candidates, sizeof candidates / sizeof *candidates));
        }
    }
    case 252: {
        double lower[MAXD], upper[MAXD];
        const uint8_t mode = u8(in);
        for (size_t i = 0; i < s->dim; ++i) {
            lower[i] = mode & 4 ? f64(in) : -1.0 - 0.25 * (double)(u8(in) % 8);
            upper[i] = mode & 8 ? f64(in) : 1.0 + 0.25 * (double)(u8(in) % 8);
        }
        return npgpe_set_bounds(h, mode & 1 ? NULL : lower, mode & 2 ? NULL : upper);
    }
    case 23: {
        n = 0;
        const size_t cap = u8(in);
        return npgpe_save(h, u8(in) & 1 ? NULL : before, cap, u8(in) & 1 ? NULL : &n);
    }
    }
    return NPGPE_OK;
}

/* Drives whole phases: asks what the phase has left, tells the objective
 * (times a scale), steps. */
static void run_phases(slot *s, input *in)
{
    const int phases = 1 + u8(in) % 8;
    double scale = f64(in);
    if (!isfinite(scale) || fabs(scale) > 1e300)
        scale = 1.0;
    for (int p = 0; p < phases; ++p) {
        for (int asks = 0; asks < 96 && npgpe_asks_left(s->h) > 0; ++asks) {
            double theta[MAXD];
            uint64_t id;
            if (npgpe_sample(s->h, theta, &id) != NPGPE_OK)
                break;
            CHECK(npgpe_report_return(s->h, id, scale * objective(theta, s->dim)) == NPGPE_OK);
        }
        const npgpe_status st = npgpe_step(s->h);
        CHECK(valid_status(st) && st != NPGPE_EINTERNAL);
        if (st == NPGPE_ENUMERIC)
            CHECK(npgpe_discard_batch(s->h) == NPGPE_OK);
        check_handle(s);
    }
}

/* A blob of this handle with one byte changed and the checksum made valid:
 * refused, or a handle that holds. */
static void load_mutated(slot *s, input *in)
{
    const size_t n = snapshot(s->h, before);
    if (n == 0)
        return;
    const size_t at = BLOB_HEADER + (size_t)(u8(in) << 8 | u8(in)) % (n - BLOB_HEADER - 4);
    before[at] = u8(in);
    fix_crc(before, n);
    /* A pending table of up to 2^24 slots is legitimate, and too large for
     * the fuzzer's memory limit. */
    const uint64_t dim = get_u64(before + 24), cap = get_u64(before + 40);
    if (dim <= 4096 && cap <= (1u << 24) && (dim + 5) * cap > (1u << 22))
        return;
    npgpe *g = NULL;
    const npgpe_status st = npgpe_load(&g, before, n);
    CHECK(st == NPGPE_OK || st == NPGPE_ECORRUPT);
    CHECK((st == NPGPE_OK) == (g != NULL));
    if (g && npgpe_dim(g) == s->dim && npgpe_batch_size(g) <= 4096) {
        npgpe_destroy(s->h);
        s->h = g; /* carry on with it */
        s->n_ids = 0;
        check_handle(s);
    } else {
        npgpe_destroy(g);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    input in = {data, size};
    memset(slots, 0, sizeof slots);
    for (int steps = 0; in.n > 0 && steps < 400; ++steps) {
        slot *s = &slots[u8(&in) % HANDLES];
        const uint8_t byte = u8(&in);
        const uint8_t op = byte >= 250 ? byte : byte % 25;
        if (op == 0 || op == 253) {
            create(s, &in, op == 253);
            continue;
        }
        if (!s->h) {
            if (op == 1)
                npgpe_destroy(NULL);
            continue;
        }
        switch (op) {
        case 1:
            npgpe_destroy(s->h);
            s->h = NULL;
            continue;
        case 20:
            round_trip(s);
            continue;
        case 21:
            run_phases(s, &in);
            continue;
        case 22:
            load_mutated(s, &in);
            continue;
        case 24:
            check_handle(s);
            continue;
        }
        double shown0[SHOWN], shown1[SHOWN];
        const size_t n0 = snapshot(s->h, before);
        if (n0 == 0)
            shown(s->h, shown0);
        const npgpe_status st = call(s, &in, op);
        CHECK(valid_status(st) && st != NPGPE_EINTERNAL);
        const char *msg = npgpe_last_error(s->h);
        CHECK(msg != NULL);
        if (st == NPGPE_OK) {
            CHECK(msg[0] == '\0');
        } else {
            CHECK(msg[0] != '\0');
            if (op != 23) { /* save writes to `before` itself */
                const size_t n1 = snapshot(s->h, after);
                CHECK(n1 == n0 && memcmp(before, after, n0) == 0);
                if (n0 == 0) {
                    shown(s->h, shown1);
                    CHECK(memcmp(shown0, shown1, sizeof shown0) == 0);
                }
            }
        }
        check_handle(s);
    }
    for (int i = 0; i < HANDLES; ++i) {
        if (slots[i].h)
            round_trip(&slots[i]);
        npgpe_destroy(slots[i].h);
        slots[i].h = NULL;
    }
    return 0;
}
