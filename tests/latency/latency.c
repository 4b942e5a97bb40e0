/*
 * Per-call latency and stack depth of the ask/tell loop, for a control period
 * to budget: npgpe_sample, npgpe_report_return and npgpe_step of Newton PGPE
 * for d = 2, 6, 20, each step control, each estimator. Not a pass/fail test.
 *
 *   npgpe-latency [--calls N] [--dim D] [--step-work W] [--fifo] [--stack-only]
 *
 * Latency: each call is timed alone (CLOCK_MONOTONIC around it, the timer's
 * own cost measured and reported as the floor); the median, 99.9th
 * percentile and maximum over N calls (default 1e5) of each function. Steps
 * are counted until N step calls, each phase of a line search or trust
 * region being one call, or until the row has run for ROW_SECONDS (the
 * regression estimator's tells at d = 20 cost p^2/2 = 26680 multiply-adds
 * each): the table gives the count behind each row. --fifo asks for SCHED_FIFO and locked memory, as a
 * real-time host would run, so that the tail shows the call and not the
 * scheduler; without it other processes' preemptions land in the maximum.
 *
 * Stack: every call of the first iterations runs on a thread whose stack is
 * painted with a pattern beforehand; the deepest byte overwritten, less that
 * of a thread making no call, is the call's stack depth. Run it with
 * LD_BIND_NOW=1 (run.sh does), else the first call into a lazily bound
 * function counts the dynamic linker's resolver.
 *
 * --dim D runs the rows of one d only. --step-work W divides the regression
 * fit's work over npgpe_step calls of at most about W multiply-adds each
 * (npgpe_set_step_work), and adds a row of the step calls that end a phase
 * (asks are left after them), which do the undivided rest of the step.
 * The rows "recommended" are the handle of
 * npgpe_create_recommended (regression with sample reuse, line search).
 *
 * Prints Markdown tables (docs/embedded.md holds a run of them).
 */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include <npgpe.h>

#define MAX_DIM 20
#define STACK_BYTES (1 << 16) /* painted before each call: the calls use a few KiB */
#define STACK_ITERATIONS 6
#define PAINT 0xa5
#define ROW_SECONDS 30 /* a row stops early after this long */

typedef struct {
    size_t dim;
    npgpe_estimator estimator;
    npgpe_step_control control;
} config;

enum { SAMPLE, REPORT, STEP, N_CALLS };
/* Under --step-work, the step calls that end a phase (asks are left after
 * them) are also recorded apart: they hold the undivided rest of the step. */
enum { STEP_END = N_CALLS, N_RECORDS };
static const char *const call_names[N_RECORDS] = {"npgpe_sample", "npgpe_report_return", "npgpe_step",
                                                  "npgpe_step ending a phase"};
static const char *const control_names[] = {"unit", "line search", "trust region"};
static const char *const estimator_names[] = {"score", "regression", "recommended"};
enum { RECOMMENDED = 2 };
static size_t step_work; /* --step-work */

/* The same concave quadratic for every d: J = -sum (i+1) (theta_i - 1)^2. */
static double objective(const double *theta, size_t d)
{
    double q = 0.0;
    for (size_t i = 0; i < d; ++i)
        q += (double)(i + 1) * (theta[i] - 1.0) * (theta[i] - 1.0);
    return -q;
}

static size_t batch_of(const config *c)
{
    if ((int)c->estimator == RECOMMENDED)
        return c->dim + 1 + (c->dim + 1) % 2; /* what npgpe_create_recommended chooses */
    const size_t p = (c->dim + 1) * (c->dim + 2) / 2; /* the regression fit's unknowns */
    return c->estimator == NPGPE_ESTIMATOR_REGRESSION ? 2 * p : 4 * (c->dim + 1);
}

static npgpe *create(const config *c)
{
    double mu[MAX_DIM], sigma[MAX_DIM];
    npgpe *h = NULL;
    for (size_t i = 0; i < c->dim; ++i) {
        mu[i] = 0.0;
        sigma[i] = 0.2;
    }
    const npgpe_status made = (int)c->estimator == RECOMMENDED
                                  ? npgpe_create_recommended(&h, c->dim, mu, sigma, 42)
                                  : npgpe_create(&h, NPGPE_NEWTON, c->dim, mu, sigma, batch_of(c), 42);
    if (made != NPGPE_OK ||
        ((int)c->estimator != RECOMMENDED && (npgpe_set_estimator(h, c->estimator) != NPGPE_OK ||
                                              npgpe_set_step_control(h, c->control) != NPGPE_OK)) ||
        npgpe_set_step_work(h, step_work) != NPGPE_OK) {
        npgpe_destroy(h);
        return NULL;
    }
    return h;
}

/* ---- one call of the loop, as a value, so that it can run on another stack */

typedef struct {
    npgpe *h;
    int which; /* SAMPLE, REPORT, STEP, or -1 for none */
    double theta[MAX_DIM];
    uint64_t id;
    double ret;
    npgpe_status status;
} call;

static void make_call(call *k)
{
    switch (k->which) {
    case SAMPLE:
        k->status = npgpe_sample(k->h, k->theta, &k->id);
        break;
    case REPORT:
        k->status = npgpe_report_return(k->h, k->id, k->ret);
        break;
    case STEP:
        k->status = npgpe_step(k->h);
        if (k->status == NPGPE_ENUMERIC)
            npgpe_discard_batch(k->h);
        break;
    default:
        k->status = NPGPE_OK;
    }
}

static long long now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

static unsigned char *stack_area;

static void *on_thread(void *arg)
{
    make_call(arg);
    return NULL;
}

/* Bytes of stack_area the call touched (from the top, where it begins). */
static size_t stack_used(call *k)
{
    pthread_attr_t attr;
    pthread_t t;
    memset(stack_area, PAINT, STACK_BYTES);
    pthread_attr_init(&attr);
    pthread_attr_setstack(&attr, stack_area, STACK_BYTES);
    if (pthread_create(&t, &attr, on_thread, k) != 0) {
        fprintf(stderr, "cannot start a thread on the painted stack\n");
        exit(1);
    }
    pthread_join(t, NULL);
    pthread_attr_destroy(&attr);
    size_t low = 0;
    while (low < STACK_BYTES && stack_area[low] == PAINT)
        ++low;
    return STACK_BYTES - low;
}

/* ---- the loop, one call at a time ------------------------------------------ */

typedef struct {
    long long *ns[N_RECORDS];
    size_t n[N_RECORDS], cap;
    size_t stack[N_RECORDS];
} record;

/* The next call the loop makes: a tell after each ask, a step when due. */
static int next_call(npgpe *h, int last)
{
    if (last == SAMPLE)
        return REPORT;
    return npgpe_asks_left(h) > 0 ? SAMPLE : STEP;
}

/* Runs the loop until `steps` step calls (or every count reaches the
 * record's capacity), timing each call; or, measuring the stack, until
 * STACK_ITERATIONS iterations are complete (every phase of a step, divided
 * or not, has run). */
static int drive(const config *c, record *r, size_t steps, int measure_stack, long long floor_ns)
{
    call k = {.h = create(c), .which = -1};
    if (!k.h)
        return 1;
    size_t step_calls = 0;
    const long long deadline = now_ns() + ROW_SECONDS * 1000000000LL;
    while (measure_stack ? npgpe_iteration(k.h) < STACK_ITERATIONS
                         : step_calls < steps && (step_calls % 64 != 0 || now_ns() < deadline)) {
        k.which = next_call(k.h, k.which);
        if (k.which == REPORT)
            k.ret = objective(k.theta, c->dim);
        if (measure_stack) {
            const size_t used = stack_used(&k);
            if (used > r->stack[k.which])
                r->stack[k.which] = used;
        } else {
            const long long t0 = now_ns();
            make_call(&k);
            const long long t = now_ns() - t0 - floor_ns;
            if (r->n[k.which] < r->cap)
                r->ns[k.which][r->n[k.which]++] = t > 0 ? t : 0;
            if (k.which == STEP && npgpe_asks_left(k.h) > 0 && r->n[STEP_END] < r->cap)
                r->ns[STEP_END][r->n[STEP_END]++] = t > 0 ? t : 0;
        }
        if (k.status != NPGPE_OK && k.status != NPGPE_ENUMERIC) {
            fprintf(stderr, "d = %zu: %s: %s\n", c->dim, call_names[k.which], npgpe_last_error(k.h));
            npgpe_destroy(k.h);
            return 1;
        }
        step_calls += k.which == STEP;
    }
    npgpe_destroy(k.h);
    return 0;
}

static int by_value(const void *a, const void *b)
{
    const long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

/* The q-quantile of sorted v (nearest rank). */
static double quantile_us(const long long *v, size_t n, double q)
{
    size_t i = (size_t)(q * (double)n + 0.5);
    i = i == 0 ? 0 : i - 1;
    return (double)v[i < n ? i : n - 1] / 1e3;
}

static long long timer_floor(void)
{
    long long best = -1;
    for (int i = 0; i < 100000; ++i) {
        const long long t0 = now_ns(), t = now_ns() - t0;
        if (best < 0 || t < best)
            best = t;
    }
    return best;
}

int main(int argc, char **argv)
{
    size_t calls = 100000;
    int fifo = 0, stack_only = 0;
    size_t only_dim = 0;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--calls") == 0 && i + 1 < argc)
            calls = (size_t)strtoul(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--fifo") == 0)
            fifo = 1;
        else if (strcmp(argv[i], "--stack-only") == 0)
            stack_only = 1;
        else if (strcmp(argv[i], "--dim") == 0 && i + 1 < argc)
            only_dim = (size_t)strtoul(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--step-work") == 0 && i + 1 < argc)
            step_work = (size_t)strtoul(argv[++i], NULL, 10);
        else {
            fprintf(stderr, "usage: %s [--calls N] [--dim D] [--step-work W] [--fifo] [--stack-only]\n", argv[0]);
            return 2;
        }
    }
    if (fifo) {
        struct sched_param sp = {.sched_priority = sched_get_priority_min(SCHED_FIFO)};
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0 || mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
            fprintf(stderr, "--fifo: SCHED_FIFO or mlockall refused (needs CAP_SYS_NICE, CAP_IPC_LOCK)\n");
            return 1;
        }
    }
    stack_area = aligned_alloc(4096, STACK_BYTES);
    record r = {.cap = calls};
    for (int w = 0; w < N_RECORDS; ++w)
        r.ns[w] = malloc(calls * sizeof *r.ns[w]);
    if (!stack_area || !r.ns[SAMPLE] || !r.ns[REPORT] || !r.ns[STEP] || !r.ns[STEP_END])
        return 1;

    /* The stack depth of a thread that makes no call. */
    call none = {.which = -1};
    const size_t stack_base = stack_used(&none);
    const long long floor_ns = timer_floor();

    const size_t dims[] = {2, 6, 20};
    printf("CLOCK_MONOTONIC, its floor (subtracted) %lld ns; up to %zu calls of each function per row%s; "
           "step work per call %zu multiply-adds (0: undivided).\n\n",
           floor_ns, calls, fifo ? ", SCHED_FIFO" : "", step_work);
    printf("| d | estimator | step control | batch | call | calls | median (us) | 99.9%% (us) | "
           "max (us) | stack (bytes) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t di = 0; di < sizeof dims / sizeof dims[0]; ++di)
        for (int e = 0; e < 3 && (only_dim == 0 || only_dim == dims[di]); ++e)
            for (int ctl = 0; ctl < 3; ++ctl) {
                if (e == RECOMMENDED && ctl != NPGPE_STEP_LINE_SEARCH)
                    continue; /* its own step control */
                const config c = {dims[di], (npgpe_estimator)e, (npgpe_step_control)ctl};
                memset(r.n, 0, sizeof r.n);
                memset(r.stack, 0, sizeof r.stack);
                /* Stack: all calls of the first iterations (every phase occurs). */
                if (drive(&c, &r, 0, 1, 0))
                    return 1;
                if (!stack_only && drive(&c, &r, calls, 0, floor_ns))
                    return 1;
                r.stack[STEP_END] = r.stack[STEP];
                for (int w = 0; w < (step_work ? N_RECORDS : N_CALLS); ++w) {
                    const size_t n = r.n[w];
                    printf("| %zu | %s | %s | %zu | `%s` |", c.dim, estimator_names[e], control_names[ctl],
                           batch_of(&c), call_names[w]);
                    printf(" %zu |", n);
                    if (n) {
                        qsort(r.ns[w], n, sizeof r.ns[w][0], by_value);
                        printf(" %.3f | %.3f | %.1f |", quantile_us(r.ns[w], n, 0.5),
                               quantile_us(r.ns[w], n, 0.999), (double)r.ns[w][n - 1] / 1e3);
                    } else {
                        printf(" | | |");
                    }
                    printf(" %zu |\n", r.stack[w] - stack_base);
                }
                fflush(stdout);
            }
    return 0;
}
