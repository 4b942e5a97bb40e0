#define _POSIX_C_SOURCE 200809L

#include "paper_common.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_cdf.h>

#ifndef PAPER_PLOT_SOURCE_DIR
#define PAPER_PLOT_SOURCE_DIR ""
#endif
#ifndef PAPER_PLOT_INSTALL_DIR
#define PAPER_PLOT_INSTALL_DIR ""
#endif

/* ---- command line ------------------------------------------------------- */

static const char common_usage[] =
    "Common flags:\n"
    "  --quick        the about-a-minute setting on 2 cores (default)\n"
    "  --medium       between quick and full\n"
    "  --full         the paper's setting\n"
    "  --seed N       master seed (default 20240); every run's seed is derived from it\n"
    "                 with splitmix64 and printed with the results\n"
    "  --threads K    worker threads (default: online processors); results do not\n"
    "                 depend on K\n"
    "  --out DIR      where CSV, Markdown and PNG files go (created if missing)\n"
    "  --no-plot      write the CSVs and tables only\n"
    "  --help         this text\n"
    "Environment: NPGPE_PYTHON (default /usr/bin/python3, which must have matplotlib),\n"
    "NPGPE_PLOT_DIR (directory of the plotting scripts).\n";

const char *paper_setting_name(paper_setting s)
{
    switch (s) {
    case PAPER_QUICK: return "quick";
    case PAPER_MEDIUM: return "medium";
    case PAPER_FULL: return "full";
    }
    return "?";
}

static unsigned online_processors(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1u : (unsigned)n;
}

int paper_parse_size(const char *opt, const char *text, size_t lo, size_t hi, size_t *out)
{
    char *end = NULL;
    errno = 0;
    unsigned long long v = strtoull(text, &end, 10);
    if (errno || end == text || *end != '\0' || text[0] == '-' || v < lo || v > hi) {
        fprintf(stderr, "%s: expected an integer in [%zu, %zu], got '%s'\n", opt, lo, hi, text);
        return -1;
    }
    *out = (size_t)v;
    return 0;
}

int paper_parse_double(const char *opt, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end != '\0' || !isfinite(v)) {
        fprintf(stderr, "%s: expected a number, got '%s'\n", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}

int paper_parse_cli(int argc, char **argv, const char *usage, const char *default_out,
                    const paper_option *extra, size_t n_extra, paper_cli *cli)
{
    cli->setting = PAPER_QUICK;
    cli->seed = 20240;
    cli->threads = online_processors();
    cli->out = default_out;
    cli->no_plot = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *next = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            fputs(common_usage, stdout);
            return 1;
        } else if (!strcmp(a, "--quick")) {
            cli->setting = PAPER_QUICK;
        } else if (!strcmp(a, "--medium")) {
            cli->setting = PAPER_MEDIUM;
        } else if (!strcmp(a, "--full")) {
            cli->setting = PAPER_FULL;
        } else if (!strcmp(a, "--no-plot")) {
            cli->no_plot = 1;
        } else if (!strcmp(a, "--seed") || !strcmp(a, "--threads") || !strcmp(a, "--out")) {
            if (!next) {
                fprintf(stderr, "%s needs a value (see --help)\n", a);
                return -1;
            }
            ++i;
            if (!strcmp(a, "--out")) {
                cli->out = next;
            } else if (!strcmp(a, "--seed")) {
                char *end = NULL;
                errno = 0;
                unsigned long long v = strtoull(next, &end, 0);
                if (errno || end == next || *end || next[0] == '-') {
                    fprintf(stderr, "--seed: expected an unsigned 64-bit integer, got '%s'\n", next);
                    return -1;
                }
                cli->seed = (uint64_t)v;
            } else {
                size_t k;
                if (paper_parse_size("--threads", next, 1, 1024, &k))
                    return -1;
                cli->threads = (unsigned)k;
            }
        } else {
            size_t j = 0;
            for (; j < n_extra; ++j)
                if (!strcmp(a, extra[j].name))
                    break;
            if (j == n_extra) {
                fprintf(stderr, "unknown argument '%s' (see --help)\n", a);
                return -1;
            }
            if (extra[j].value) {
                if (!next) {
                    fprintf(stderr, "%s needs a value (see --help)\n", a);
                    return -1;
                }
                *extra[j].value = next;
                ++i;
            } else {
                *extra[j].flag = 1;
            }
        }
    }
    return 0;
}

/* ---- seeds, time, status -------------------------------------------------- */

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

uint64_t paper_derive_seed(uint64_t master, uint64_t a, uint64_t b, uint64_t c)
{
    return splitmix64(splitmix64(splitmix64(splitmix64(master) ^ a) ^ b) ^ c);
}

double paper_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double paper_cpu_seconds(void)
{
    struct rusage u;
    if (getrusage(RUSAGE_SELF, &u) != 0)
        return NAN;
    return (double)u.ru_utime.tv_sec + 1e-6 * (double)u.ru_utime.tv_usec +
           (double)u.ru_stime.tv_sec + 1e-6 * (double)u.ru_stime.tv_usec;
}

void paper_format_times(double wall_start, double cpu_start, char *buf, size_t n)
{
    char w[32], c[32];
    paper_format_duration(paper_now() - wall_start, w, sizeof w);
    paper_format_duration(paper_cpu_seconds() - cpu_start, c, sizeof c);
    snprintf(buf, n, "wall time %s (CPU time %s)", w, c);
}

int paper_fail(npgpe_status s, const char *what, const char *message)
{
    if (s == NPGPE_OK)
        return 0;
    fprintf(stderr, "%s: %s: %s\n", what, npgpe_status_string(s), message ? message : "");
    return 1;
}

/* ---- parallel loops ---------------------------------------------------- */

typedef struct {
    pthread_mutex_t lock;
    pthread_cond_t changed;
    size_t next, done, n_tasks, chunk;
    int result;
    unsigned running;
    paper_task_fn fn;
    void *ctx;
} pool_state;

typedef struct {
    pool_state *pool;
    unsigned thread;
} pool_worker;

static void *pool_main(void *arg)
{
    pool_worker *w = arg;
    pool_state *p = w->pool;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        if (p->result != 0 || p->next >= p->n_tasks) {
            --p->running;
            pthread_cond_signal(&p->changed);
            pthread_mutex_unlock(&p->lock);
            return NULL;
        }
        size_t begin = p->next, end = begin + p->chunk;
        if (end > p->n_tasks)
            end = p->n_tasks;
        p->next = end;
        pthread_mutex_unlock(&p->lock);

        int r = 0;
        for (size_t i = begin; i < end && r == 0; ++i)
            r = p->fn(p->ctx, i, w->thread);

        pthread_mutex_lock(&p->lock);
        p->done += end - begin;
        if (r != 0 && p->result == 0)
            p->result = r;
        pthread_mutex_unlock(&p->lock);
    }
}

int paper_parallel_for(size_t n_tasks, size_t chunk, unsigned threads, paper_task_fn fn,
                       void *ctx, paper_monitor_fn monitor, void *monitor_ctx)
{
    if (threads < 1)
        threads = 1;
    if (chunk < 1)
        chunk = 1;
    pool_state p;
    memset(&p, 0, sizeof p);
    pthread_mutex_init(&p.lock, NULL);
    pthread_cond_init(&p.changed, NULL);
    p.n_tasks = n_tasks;
    p.chunk = chunk;
    p.fn = fn;
    p.ctx = ctx;

    pool_worker *workers = calloc(threads, sizeof *workers);
    pthread_t *ids = calloc(threads, sizeof *ids);
    if (!workers || !ids) {
        free(workers);
        free(ids);
        fprintf(stderr, "out of memory starting %u threads\n", threads);
        return -1;
    }
    unsigned started = 0;
    pthread_mutex_lock(&p.lock);
    for (unsigned t = 0; t < threads; ++t) {
        workers[t].pool = &p;
        workers[t].thread = t;
        p.running++;
        if (pthread_create(&ids[t], NULL, pool_main, &workers[t]) != 0) {
            p.running--;
            break;
        }
        ++started;
    }
    if (started == 0) {
        pthread_mutex_unlock(&p.lock);
        fprintf(stderr, "could not start a worker thread\n");
        free(workers);
        free(ids);
        return -1;
    }
    while (p.running > 0) {
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 500000000L;
        if (until.tv_nsec >= 1000000000L) {
            until.tv_sec += 1;
            until.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&p.changed, &p.lock, &until);
        if (monitor && p.running > 0) {
            size_t done = p.done;
            pthread_mutex_unlock(&p.lock);
            monitor(monitor_ctx, done, 0);
            pthread_mutex_lock(&p.lock);
        }
    }
    pthread_mutex_unlock(&p.lock);
    for (unsigned t = 0; t < started; ++t)
        pthread_join(ids[t], NULL);
    if (monitor)
        monitor(monitor_ctx, p.done, 1);
    pthread_cond_destroy(&p.changed);
    pthread_mutex_destroy(&p.lock);
    free(workers);
    free(ids);
    return p.result;
}

/* ---- progress on stderr ------------------------------------------------ */

void paper_format_duration(double s, char *buf, size_t n)
{
    if (!(s >= 0) || !isfinite(s))
        snprintf(buf, n, "?");
    else if (s < 60)
        snprintf(buf, n, "%.1f s", s);
    else if (s < 3600)
        snprintf(buf, n, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
    else
        snprintf(buf, n, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
}

void paper_progress_init(paper_progress *p, const char *program)
{
    p->program = program;
    p->start = paper_now();
    p->last = -1e30;
    p->tty = isatty(STDERR_FILENO);
}

void paper_progress_print(paper_progress *p, double fraction, int force, const char *fmt, ...)
{
    const double now = paper_now();
    /* On a terminal the line is redrawn often; in a log, a line every 5 s. */
    const double every = p->tty ? 0.5 : 5.0;
    if (!force && now - p->last < every)
        return;
    p->last = now;
    char text[256], el[32], rem[32];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    const double elapsed = now - p->start;
    paper_format_duration(elapsed, el, sizeof el);
    if (fraction > 0 && fraction <= 1)
        paper_format_duration(elapsed * (1 - fraction) / fraction, rem, sizeof rem);
    else
        snprintf(rem, sizeof rem, "?");
    fprintf(stderr, "%s[%s] %s | elapsed %s | remaining ~%s%s", p->tty ? "\r\033[K" : "",
            p->program, text, el, rem, p->tty ? "" : "\n");
    fflush(stderr);
}

void paper_progress_done(paper_progress *p)
{
    if (p->tty)
        fputc('\n', stderr);
    p->last = -1e30;
}

void paper_progress_finish(paper_progress *p, double wall_start, double cpu_start, char *buf,
                           size_t n)
{
    paper_progress_done(p);
    paper_format_times(wall_start, cpu_start, buf, n);
}

/* ---- statistics -------------------------------------------------------- */

int paper_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

paper_stats paper_stats_of(const double *x, size_t n)
{
    paper_stats s = {n, NAN, NAN, NAN};
    if (n == 0)
        return s;
    double m = 0;
    for (size_t i = 0; i < n; ++i)
        m += x[i];
    m /= (double)n;
    s.mean = m;
    if (n < 2)
        return s;
    double ss = 0;
    for (size_t i = 0; i < n; ++i)
        ss += (x[i] - m) * (x[i] - m);
    s.sd = sqrt(ss / (double)(n - 1));
    s.ci95 = gsl_cdf_tdist_Pinv(0.975, (double)(n - 1)) * s.sd / sqrt((double)n);
    return s;
}

/* ---- files ------------------------------------------------------------- */

int paper_mkdir_p(const char *dir)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s", dir) >= (int)sizeof path) {
        fprintf(stderr, "output directory name too long: %s\n", dir);
        return -1;
    }
    for (char *c = path + 1; *c; ++c) {
        if (*c != '/')
            continue;
        *c = '\0';
        if (mkdir(path, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "cannot create %s: %s\n", path, strerror(errno));
            return -1;
        }
        *c = '/';
    }
    if (mkdir(path, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "cannot create %s: %s\n", path, strerror(errno));
        return -1;
    }
    return 0;
}

FILE *paper_open_out(const char *dir, const char *name)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f)
        fprintf(stderr, "cannot write %s: %s\n", path, strerror(errno));
    return f;
}

int paper_emit(const char *dir, const char *name, const char *text)
{
    fputs(text, stdout);
    fflush(stdout);
    FILE *f = paper_open_out(dir, name);
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f) == 0 ? 0 : -1;
}

/* ---- text and tables ---------------------------------------------------- */

static void text_vprintf(paper_text *t, const char *fmt, va_list ap)
{
    va_list copy;
    va_copy(copy, ap);
    int need = vsnprintf(NULL, 0, fmt, copy);
    va_end(copy);
    if (need < 0)
        return;
    if (t->len + (size_t)need + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : 256;
        while (cap < t->len + (size_t)need + 1)
            cap *= 2;
        char *d = realloc(t->data, cap);
        if (!d) {
            fprintf(stderr, "out of memory\n");
            exit(1);
        }
        t->data = d;
        t->cap = cap;
    }
    vsnprintf(t->data + t->len, (size_t)need + 1, fmt, ap);
    t->len += (size_t)need;
}

void paper_text_printf(paper_text *t, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    text_vprintf(t, fmt, ap);
    va_end(ap);
}

void paper_text_free(paper_text *t)
{
    free(t->data);
    t->data = NULL;
    t->len = t->cap = 0;
}

void paper_table_init(paper_table *t, size_t cols)
{
    t->cols = cols;
    t->rows = 0;
    t->cap = 0;
    t->cells = NULL;
}

void paper_table_cell(paper_table *t, size_t row, size_t col, const char *fmt, ...)
{
    if (col >= t->cols)
        return;
    if (row >= t->cap) {
        size_t cap = t->cap ? t->cap : 8;
        while (cap <= row)
            cap *= 2;
        char **c = realloc(t->cells, cap * t->cols * sizeof *c);
        if (!c) {
            fprintf(stderr, "out of memory\n");
            exit(1);
        }
        memset(c + t->cap * t->cols, 0, (cap - t->cap) * t->cols * sizeof *c);
        t->cells = c;
        t->cap = cap;
    }
    if (row >= t->rows)
        t->rows = row + 1;
    paper_text s = {0};
    va_list ap;
    va_start(ap, fmt);
    text_vprintf(&s, fmt, ap);
    va_end(ap);
    free(t->cells[row * t->cols + col]);
    t->cells[row * t->cols + col] = s.data;
}

/* Display width of UTF-8 text: counts code points, not bytes. */
static size_t display_width(const char *s)
{
    size_t w = 0;
    for (; s && *s; ++s)
        if (((unsigned char)*s & 0xC0) != 0x80)
            ++w;
    return w;
}

void paper_table_render(const paper_table *t, paper_text *out)
{
    size_t *width = calloc(t->cols, sizeof *width);
    if (!width)
        return;
    for (size_t r = 0; r < t->rows; ++r)
        for (size_t c = 0; c < t->cols; ++c) {
            size_t w = display_width(t->cells[r * t->cols + c]);
            if (w > width[c])
                width[c] = w;
        }
    for (size_t r = 0; r < t->rows; ++r) {
        paper_text_printf(out, "|");
        for (size_t c = 0; c < t->cols; ++c) {
            const char *s = t->cells[r * t->cols + c] ? t->cells[r * t->cols + c] : "";
            paper_text_printf(out, " %s%*s |", s, (int)(width[c] - display_width(s)), "");
        }
        paper_text_printf(out, "\n");
        if (r == 0) {
            paper_text_printf(out, "|");
            for (size_t c = 0; c < t->cols; ++c) {
                paper_text_printf(out, "%s", c == 0 ? ":" : "-");
                for (size_t k = 0; k < width[c]; ++k)
                    paper_text_printf(out, "-");
                paper_text_printf(out, "%s|", c == 0 ? "-" : ":");
            }
            paper_text_printf(out, "\n");
        }
    }
    free(width);
}

void paper_table_free(paper_table *t)
{
    for (size_t i = 0; i < t->rows * t->cols; ++i)
        free(t->cells[i]);
    free(t->cells);
    t->cells = NULL;
    t->rows = t->cap = 0;
}

/* ---- plotting ------------------------------------------------------------ */

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int paper_plot(const paper_cli *cli, const char *script)
{
    if (cli->no_plot)
        return 1;
    const char *dirs[3] = {getenv("NPGPE_PLOT_DIR"), PAPER_PLOT_SOURCE_DIR, PAPER_PLOT_INSTALL_DIR};
    char path[PATH_MAX] = "";
    for (int i = 0; i < 3; ++i) {
        if (!dirs[i] || !dirs[i][0])
            continue;
        snprintf(path, sizeof path, "%s/%s", dirs[i], script);
        if (is_file(path))
            break;
        path[0] = '\0';
    }
    if (!path[0]) {
        fprintf(stderr, "plot: %s not found (set NPGPE_PLOT_DIR); the CSV files in %s are "
                "complete, no PNG was written\n", script, cli->out);
        return -1;
    }
    const char *python = getenv("NPGPE_PYTHON");
    if (!python || !python[0])
        python = "/usr/bin/python3";
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        fprintf(stderr, "plot: fork failed: %s; no PNG was written\n", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        /* The script's chatter goes to stderr: stdout carries the tables only. */
        dup2(STDERR_FILENO, STDOUT_FILENO);
        execl(python, python, path, cli->out, (char *)NULL);
        fprintf(stderr, "plot: cannot run %s: %s\n", python, strerror(errno));
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "plot: %s %s failed (is matplotlib installed for %s? apt-get install "
                "python3-matplotlib); the CSV files in %s are complete, no PNG was written\n",
                python, path, python, cli->out);
        return -1;
    }
    return 0;
}
