/*
 * Shared plumbing of the paper's experiment programs (npgpe-table1,
 * npgpe-figure2, npgpe-table2): the command line, derived seeds, a thread
 * pool with a progress monitor, statistics, CSV and Markdown output, and the
 * call to the plotting scripts. Nothing here knows about the experiments.
 */
#ifndef PAPER_COMMON_H
#define PAPER_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <npgpe.h>

/* ---- command line ------------------------------------------------------- */

typedef enum { PAPER_QUICK = 0, PAPER_MEDIUM = 1, PAPER_FULL = 2 } paper_setting;

typedef struct {
    paper_setting setting; /* --quick (default), --medium, --full */
    uint64_t seed;         /* --seed N, default 20240 */
    unsigned threads;      /* --threads K, default: online processors */
    const char *out;       /* --out DIR, default out/<program> */
    int no_plot;           /* --no-plot */
} paper_cli;

/* A program-specific option: `name` (with its dashes) takes a value when
 * `value` is non-NULL; the parser stores the text there. */
typedef struct {
    const char *name;
    const char **value; /* NULL: a flag, then *flag is set to 1 */
    int *flag;
} paper_option;

/*
 * Parses argv. `usage` is printed for --help, followed by the common flags.
 * Returns 0 to run, 1 when --help was printed (exit 0), -1 on a bad argument
 * (a message is printed; exit 2). `default_out` is used when --out is absent.
 */
int paper_parse_cli(int argc, char **argv, const char *usage, const char *default_out,
                    const paper_option *extra, size_t n_extra, paper_cli *cli);
const char *paper_setting_name(paper_setting s);

/* Parses an unsigned or double value of a program-specific option; prints
 * a message and returns -1 when the text is not a valid value. */
int paper_parse_size(const char *opt, const char *text, size_t lo, size_t hi, size_t *out);
int paper_parse_double(const char *opt, const char *text, double *out);

/* ---- seeds, time, status -------------------------------------------------- */

/* A run's seed from the master seed and up to three labels (method id, batch
 * or domain, run index): splitmix64 applied to each in turn, so every run is
 * reproducible on its own from the printed master seed. */
uint64_t paper_derive_seed(uint64_t master, uint64_t a, uint64_t b, uint64_t c);

double paper_now(void); /* monotonic seconds */
double paper_cpu_seconds(void); /* user + system time of the process, all threads */
/* "wall time W (CPU time C)" since the given starts, for captions. */
void paper_format_times(double wall_start, double cpu_start, char *buf, size_t n);

/* Prints "what: status: message" to stderr and returns 1 when s is not OK. */
int paper_fail(npgpe_status s, const char *what, const char *message);

/* ---- parallel loops ---------------------------------------------------- */

/* One task of a parallel loop, run by thread `thread` (0 .. threads-1).
 * Returns 0, or non-zero to stop the loop (the error is reported by it). */
typedef int (*paper_task_fn)(void *ctx, size_t task, unsigned thread);
/* Called about every 0.5 s by the calling thread while the loop runs, and
 * once at the end (final = 1). */
typedef void (*paper_monitor_fn)(void *ctx, size_t tasks_done, int final);

/*
 * Runs fn(ctx, i, thread) for i = 0 .. n_tasks-1 on `threads` pthreads, tasks
 * handed out in increasing order in chunks of `chunk`. Whatever the thread
 * count, a task's result must depend only on i (seed per task, one model handle
 * per thread). Returns 0, or the first non-zero task result.
 */
int paper_parallel_for(size_t n_tasks, size_t chunk, unsigned threads, paper_task_fn fn,
                       void *ctx, paper_monitor_fn monitor, void *monitor_ctx);

/* ---- progress on stderr ------------------------------------------------ */

typedef struct {
    const char *program;
    double start;
    double last;
    int tty;
} paper_progress;

void paper_progress_init(paper_progress *p, const char *program);
/* Prints "[program] <text> | elapsed E | remaining R" when at least `every`
 * seconds passed since the last print (or force). `fraction` is the share of
 * the work done, for the remaining-time estimate (<= 0: unknown). */
void paper_progress_print(paper_progress *p, double fraction, int force, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
void paper_progress_done(paper_progress *p);
/* The end of the timed work: the progress line closed, and "wall time W (CPU
 * time C)" since the given starts in buf, for the caption. */
void paper_progress_finish(paper_progress *p, double wall_start, double cpu_start, char *buf,
                           size_t n);
void paper_format_duration(double seconds, char *buf, size_t n);

/* ---- statistics -------------------------------------------------------- */

typedef struct {
    size_t n;
    double mean, sd, ci95; /* ci95: half width, Student t with n-1 dof */
} paper_stats;

paper_stats paper_stats_of(const double *x, size_t n);

/* qsort's comparison of doubles, ascending. */
int paper_cmp_double(const void *a, const void *b);

/* ---- files ------------------------------------------------------------- */

/* mkdir -p. Returns 0 or -1 (message printed). */
int paper_mkdir_p(const char *dir);
/* Opens DIR/name for writing; prints a message and returns NULL on failure. */
FILE *paper_open_out(const char *dir, const char *name);
/* Writes `text` both to stdout and to DIR/name. */
int paper_emit(const char *dir, const char *name, const char *text);

/* ---- a growable text buffer for Markdown tables -------------------------- */

typedef struct {
    char *data;
    size_t len, cap;
} paper_text;

void paper_text_printf(paper_text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void paper_text_free(paper_text *t);

/* A Markdown table: cells are strings, column widths aligned. */
typedef struct {
    size_t cols, rows, cap;
    char **cells; /* rows x cols, row 0 is the header */
} paper_table;

void paper_table_init(paper_table *t, size_t cols);
void paper_table_cell(paper_table *t, size_t row, size_t col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
void paper_table_render(const paper_table *t, paper_text *out);
void paper_table_free(paper_table *t);

/* ---- plotting ------------------------------------------------------------ */

/*
 * Runs the matplotlib script `script` (a file name in the plot directory:
 * $NPGPE_PLOT_DIR, else the source tree's examples/paper/plot, else the
 * installed share/npgpe/paper/plot) with the output directory as argument,
 * using $NPGPE_PYTHON or /usr/bin/python3. On failure the CSVs stay and a
 * message says so on stderr. Returns 0 when the plot was written.
 */
int paper_plot(const paper_cli *cli, const char *script);

#endif /* PAPER_COMMON_H */
