/*
 * parallel_quadrotor: evaluate each batch of N-PGPE on the quadrotor with all
 * cores, one model handle per thread.
 *
 * The optimizer is used from the main thread only (a handle must not be
 * shared between threads without a lock): it asks the whole batch with
 * npgpe_sample_batch, the worker threads fly it, each with its own
 * npgpe_quadrotor handle, and the main thread tells the returns back with
 * npgpe_report_batch and steps. A return depends only on its gains, so the mu
 * trajectory is the same whatever the number of threads; the program checks
 * that, and prints the speed-up of K threads over one.
 *
 *   parallel_quadrotor [--threads K] [--batch B] [--iterations I] [--seed S]
 *
 * Defaults: K = the online processors, B = 64 policies per step (32 for the
 * gradient and 32 for the Hessian), I = 2, S = 1; the paper's quadrotor
 * setting: rho0 = [1, -1, 80, 0.8, 0.8, 1.6], Sigma = 0.01^2 I, L1 reward.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <npgpe.h>

#include "example_args.h"

#define DIM 6

typedef struct {
    npgpe_quadrotor **models; /* one per worker */
    const double *thetas;     /* batch x DIM */
    double *returns;          /* batch */
    size_t batch;
    size_t next; /* next policy to fly, under lock */
    pthread_mutex_t lock;
    int failed;
} batch_work;

typedef struct {
    batch_work *work;
    unsigned index;
    double cpu; /* CPU seconds of this worker in the batch */
} worker_arg;

static double clock_seconds(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now(void) { return clock_seconds(CLOCK_MONOTONIC); }

/* The 1-minute load average: other processes competing for the cores. */
static double load_average(void)
{
    double l = -1.0;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &l) != 1)
            l = -1.0;
        fclose(f);
    }
    return l;
}

/* Flights are milliseconds long: handing them out one at a time balances the
 * load (a diverged flight ends early) at no measurable cost. */
static void *fly_some(void *p)
{
    worker_arg *a = p;
    batch_work *w = a->work;
    npgpe_quadrotor *q = w->models[a->index];
    const double cpu0 = clock_seconds(CLOCK_THREAD_CPUTIME_ID);
    for (;;) {
        pthread_mutex_lock(&w->lock);
        const size_t i = w->next++;
        pthread_mutex_unlock(&w->lock);
        if (i >= w->batch) {
            a->cpu = clock_seconds(CLOCK_THREAD_CPUTIME_ID) - cpu0;
            return NULL;
        }
        const npgpe_status s = npgpe_quadrotor_return(q, w->thetas + i * DIM, &w->returns[i]);
        if (s != NPGPE_OK) {
            fprintf(stderr, "npgpe_quadrotor_return: %s: %s\n", npgpe_status_string(s),
                    npgpe_quadrotor_last_error(q));
            pthread_mutex_lock(&w->lock);
            w->failed = 1;
            pthread_mutex_unlock(&w->lock);
        }
    }
}

/* Flies thetas on `threads` threads (the calling one among them); adds each
 * worker's CPU seconds to cpu[worker]. */
static int fly_batch(batch_work *w, unsigned threads, double *cpu)
{
    pthread_t tid[256];
    worker_arg args[256];
    w->next = 0;
    w->failed = 0;
    for (unsigned t = 0; t < threads; ++t) {
        args[t].work = w;
        args[t].index = t;
        args[t].cpu = 0.0;
    }
    unsigned started = 1;
    for (; started < threads; ++started)
        if (pthread_create(&tid[started], NULL, fly_some, &args[started]) != 0) {
            fprintf(stderr, "pthread_create failed; going on with %u threads\n", started);
            break;
        }
    fly_some(&args[0]);
    for (unsigned t = 1; t < started; ++t)
        pthread_join(tid[t], NULL);
    for (unsigned t = 0; t < started; ++t)
        cpu[t] += args[t].cpu;
    return w->failed ? -1 : 0;
}

static int check(npgpe_status s, const npgpe *h, const char *what)
{
    if (s == NPGPE_OK)
        return 0;
    fprintf(stderr, "%s: %s: %s\n", what, npgpe_status_string(s), npgpe_last_error(h));
    return -1;
}

/* I iterations of N-PGPE with `threads` threads; writes mu after each step
 * to trace (I x DIM), the wall seconds spent flying to *flying and each
 * worker's CPU seconds to cpu[worker]. */
static int optimize(unsigned threads, size_t batch, size_t iterations, uint64_t seed,
                    npgpe_quadrotor **models, double *trace, double *flying, double *cpu,
                    double *first_return)
{
    const double rho0[DIM] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};
    const double sigma[DIM] = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
    npgpe *h = NULL;
    if (check(npgpe_create(&h, NPGPE_NEWTON, DIM, rho0, sigma, batch, seed), NULL, "npgpe_create"))
        return -1;
    double *thetas = malloc(batch * DIM * sizeof *thetas), *rets = malloc(batch * sizeof *rets);
    uint64_t *ids = malloc(batch * sizeof *ids);
    batch_work w = {models, thetas, rets, batch, 0, PTHREAD_MUTEX_INITIALIZER, 0};
    int rc = thetas && rets && ids ? 0 : -1;
    *flying = 0.0;
    for (unsigned t = 0; t < threads; ++t)
        cpu[t] = 0.0;
    /* batch <= 4096: within the default max_pending, so one ask takes the whole batch. */
    for (size_t it = 0; rc == 0 && it < iterations; ++it) {
        rc = check(npgpe_sample_batch(h, batch, thetas, ids), h, "npgpe_sample_batch");
        if (rc)
            break;
        const double t0 = now();
        rc = fly_batch(&w, threads, cpu);
        *flying += now() - t0;
        if (it == 0)
            *first_return = rets[0];
        if (rc == 0)
            rc = check(npgpe_report_batch(h, batch, ids, rets), h, "npgpe_report_batch");
        if (rc == 0)
            rc = check(npgpe_step(h), h, "npgpe_step");
        if (rc == 0)
            npgpe_get_mean(h, trace + it * DIM);
    }
    free(thetas);
    free(rets);
    free(ids);
    npgpe_destroy(h);
    return rc;
}

int main(int argc, char **argv)
{
    long online = sysconf(_SC_NPROCESSORS_ONLN);
    unsigned long long threads = online > 0 ? (unsigned long long)online : 1, batch = 64,
                       iterations = 2, seed = 1;
    for (int i = 1; i < argc; ++i) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int bad;
        if (strcmp(argv[i], "--threads") == 0)
            bad = parse_count(argv[i], v, 1, 256, &threads);
        else if (strcmp(argv[i], "--batch") == 0)
            bad = parse_count(argv[i], v, 4, 4096, &batch);
        else if (strcmp(argv[i], "--iterations") == 0)
            bad = parse_count(argv[i], v, 1, 1000, &iterations);
        else if (strcmp(argv[i], "--seed") == 0)
            bad = parse_count(argv[i], v, 0, UINT64_MAX, &seed);
        else {
            fprintf(stderr, "usage: %s [--threads K] [--batch B] [--iterations I] [--seed S]\n", argv[0]);
            return strcmp(argv[i], "--help") == 0 ? 0 : 2;
        }
        if (bad)
            return 2;
        ++i;
    }

    npgpe_quadrotor *models[256] = {0};
    for (unsigned t = 0; t < threads; ++t)
        if (npgpe_quadrotor_create(&models[t], NPGPE_DISTANCE_L1) != NPGPE_OK) {
            fprintf(stderr, "npgpe_quadrotor_create failed\n");
            return 1;
        }
    double *trace1 = malloc(iterations * DIM * sizeof *trace1);
    double *traceK = malloc(iterations * DIM * sizeof *traceK);
    if (!trace1 || !traceK)
        return 1;
    double t1, tK, r1, rK, cpu1[1], cpuK[256];
    printf("N-PGPE on the quadrotor, batch %llu, %llu iterations, seed %llu; load average %.2f\n",
           batch, iterations, seed, load_average());
    if (optimize(1, batch, iterations, seed, models, trace1, &t1, cpu1, &r1) ||
        optimize((unsigned)threads, batch, iterations, seed, models, traceK, &tK, cpuK, &rK))
        return 1;
    const size_t flights = (size_t)(batch * iterations);
    printf("  1 thread : %7.3f s flying, %6.1f flights/s (CPU %.3f s)\n", t1, (double)flights / t1,
           cpu1[0]);
    printf("  %u threads: %7.3f s flying, %6.1f flights/s (CPU per thread:", (unsigned)threads, tK,
           (double)flights / tK);
    for (unsigned t = 0; t < threads; ++t)
        printf(" %.3f", cpuK[t]);
    printf(" s)\n");
    printf("  speed-up of %u threads over 1: %.2fx (wall time; other processes share the cores "
           "when the load average exceeds 0)\n", (unsigned)threads, t1 / tK);
    double busiest = 0.0;
    for (unsigned t = 0; t < threads; ++t)
        busiest = cpuK[t] > busiest ? cpuK[t] : busiest;
    printf("  work split: 1-thread CPU / busiest thread's CPU = %.2fx (the speed-up on idle cores)\n",
           cpu1[0] / busiest);
    printf("  mu after %llu steps: [", iterations);
    for (int i = 0; i < DIM; ++i)
        printf("%s%.6g", i ? ", " : "", traceK[(iterations - 1) * DIM + i]);
    printf("]\n");
    const int same = memcmp(trace1, traceK, iterations * DIM * sizeof *trace1) == 0 && r1 == rK;
    printf("  mu trajectory with %u threads %s the 1-thread one\n", (unsigned)threads,
           same ? "is bit-identical to" : "DIFFERS from");
    printf("summary\t%u\t%.3f\t%.3f\t%.3f\t%.3f\t%d\t%.2f\n", (unsigned)threads, t1, tK, t1 / tK,
           cpu1[0] / busiest, same, load_average());
    for (unsigned t = 0; t < threads; ++t)
        npgpe_quadrotor_destroy(models[t]);
    free(trace1);
    free(traceK);
    return same ? 0 : 1;
}
