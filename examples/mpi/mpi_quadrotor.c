/*
 * mpi_quadrotor: N-PGPE on the quadrotor with the rollouts of each batch
 * spread over MPI ranks.
 *
 * Rank 0 owns the optimizer handle. Each iteration it asks the whole batch
 * (npgpe_sample_batch), scatters the policies (MPI_Scatterv, 6 doubles
 * each, contiguous blocks of about batch/ranks), flies its own block, gathers
 * the returns (MPI_Gatherv, one double each), tells them back
 * (npgpe_report_batch) and steps. The other ranks only fly, each with its own
 * npgpe_quadrotor handle. A return depends only on its gains, so the mu
 * trajectory is the same for any number of ranks, and the same as the
 * single-process run with the same seed.
 *
 *   mpirun -np K mpi_quadrotor [--batch B] [--iterations I] [--seed S]
 *                              [--check] [--trajectory FILE]
 *   mpi_quadrotor --serial [--batch B] [--iterations I] [--seed S] [--trajectory FILE]
 *
 *   --check       afterwards rank 0 repeats the run alone, without MPI, and
 *                 compares the two mu trajectories bit for bit (exit 1 if
 *                 they differ)
 *   --serial      the single-process run: no MPI at all
 *   --trajectory  rank 0 writes mu after every step, in hexadecimal floats
 * Defaults: B = 64, I = 2, S = 1; rho0 = [1, -1, 80, 0.8, 0.8, 1.6],
 * Sigma = 0.01^2 I, L1 reward. Rank 0 prints the time per iteration and where
 * it goes (its optimizer calls, the scatter, flying, the gather).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mpi.h>

#include <npgpe.h>

#include "../example_args.h"

#define DIM 6

typedef struct {
    size_t batch, iterations;
    uint64_t seed;
} settings;

typedef struct {
    double wall, optimizer, scatter, fly, gather; /* seconds, rank 0 */
    double fly_max, fly_sum;                      /* flying seconds over the ranks */
} timings;

static const double rho0[DIM] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};
static const double sigma[DIM] = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};

static int lib_fail(npgpe_status s, const npgpe *h, const char *what)
{
    if (s == NPGPE_OK)
        return 0;
    fprintf(stderr, "%s: %s: %s\n", what, npgpe_status_string(s), npgpe_last_error(h));
    return 1;
}

static int fly(npgpe_quadrotor *q, const double *thetas, size_t n, double *rets)
{
    for (size_t i = 0; i < n; ++i) {
        const npgpe_status s = npgpe_quadrotor_return(q, thetas + i * DIM, &rets[i]);
        if (s != NPGPE_OK) {
            fprintf(stderr, "npgpe_quadrotor_return: %s: %s\n", npgpe_status_string(s),
                    npgpe_quadrotor_last_error(q));
            return 1;
        }
    }
    return 0;
}

/* The single-process run: ask, fly everything here, tell, step. */
static int run_serial(const settings *set, npgpe_quadrotor *q, double *trace)
{
    npgpe *h = NULL;
    if (lib_fail(npgpe_create(&h, NPGPE_NEWTON, DIM, rho0, sigma, set->batch, set->seed), NULL,
                 "npgpe_create"))
        return 1;
    double *thetas = malloc(set->batch * DIM * sizeof *thetas), *rets = malloc(set->batch * sizeof *rets);
    uint64_t *ids = malloc(set->batch * sizeof *ids);
    int rc = thetas && rets && ids ? 0 : 1;
    for (size_t it = 0; rc == 0 && it < set->iterations; ++it) {
        rc = lib_fail(npgpe_sample_batch(h, set->batch, thetas, ids), h, "npgpe_sample_batch") ||
             fly(q, thetas, set->batch, rets) ||
             lib_fail(npgpe_report_batch(h, set->batch, ids, rets), h, "npgpe_report_batch") ||
             lib_fail(npgpe_step(h), h, "npgpe_step") ||
             lib_fail(npgpe_get_mean(h, trace + it * DIM), h, "npgpe_get_mean");
    }
    free(thetas);
    free(rets);
    free(ids);
    npgpe_destroy(h);
    return rc;
}

/* The distributed run; every rank calls it. trace and t are rank 0's. */
static int run_mpi(const settings *set, npgpe_quadrotor *q, double *trace, timings *t)
{
    int rank, ranks;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const size_t batch = set->batch;
    /* Contiguous blocks: rank r flies counts[r] policies from displs[r]. */
    int *counts = malloc((size_t)ranks * sizeof *counts), *displs = malloc((size_t)ranks * sizeof *displs);
    int *counts6 = malloc((size_t)ranks * sizeof *counts6), *displs6 = malloc((size_t)ranks * sizeof *displs6);
    if (!counts || !displs || !counts6 || !displs6)
        MPI_Abort(MPI_COMM_WORLD, 1);
    for (int r = 0, at = 0; r < ranks; ++r) {
        counts[r] = (int)(batch / (size_t)ranks + ((size_t)r < batch % (size_t)ranks));
        displs[r] = at;
        counts6[r] = DIM * counts[r];
        displs6[r] = DIM * at;
        at += counts[r];
    }
    const size_t mine = (size_t)counts[rank];
    double *my_thetas = malloc((mine ? mine : 1) * DIM * sizeof *my_thetas);
    double *my_rets = malloc((mine ? mine : 1) * sizeof *my_rets);
    double *thetas = NULL, *rets = NULL;
    uint64_t *ids = NULL;
    npgpe *h = NULL;
    int go = 1;
    if (rank == 0) {
        thetas = malloc(batch * DIM * sizeof *thetas);
        rets = malloc(batch * sizeof *rets);
        ids = malloc(batch * sizeof *ids);
        if (!thetas || !rets || !ids ||
            lib_fail(npgpe_create(&h, NPGPE_NEWTON, DIM, rho0, sigma, batch, set->seed), NULL, "npgpe_create"))
            go = 0;
    }
    memset(t, 0, sizeof *t);
    double fly_time = 0.0;
    MPI_Barrier(MPI_COMM_WORLD);
    const double start = MPI_Wtime();
    for (size_t it = 0; it < set->iterations; ++it) {
        double t0 = MPI_Wtime();
        if (rank == 0 && go)
            go = !lib_fail(npgpe_sample_batch(h, batch, thetas, ids), h, "npgpe_sample_batch");
        MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD); /* rank 0 failed: everyone stops */
        if (!go)
            break;
        double t1 = MPI_Wtime();
        MPI_Scatterv(thetas, counts6, displs6, MPI_DOUBLE, my_thetas, counts6[rank], MPI_DOUBLE, 0,
                     MPI_COMM_WORLD);
        double t2 = MPI_Wtime();
        const int bad = fly(q, my_thetas, mine, my_rets);
        double t3 = MPI_Wtime();
        fly_time += t3 - t2;
        MPI_Gatherv(my_rets, counts[rank], MPI_DOUBLE, rets, counts, displs, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        int any_bad = 0;
        MPI_Reduce(&bad, &any_bad, 1, MPI_INT, MPI_LOR, 0, MPI_COMM_WORLD);
        double t4 = MPI_Wtime();
        if (rank == 0) {
            go = !any_bad &&
                 !lib_fail(npgpe_report_batch(h, batch, ids, rets), h, "npgpe_report_batch") &&
                 !lib_fail(npgpe_step(h), h, "npgpe_step") &&
                 !lib_fail(npgpe_get_mean(h, trace + it * DIM), h, "npgpe_get_mean");
            const double t5 = MPI_Wtime();
            t->optimizer += (t1 - t0) + (t5 - t4);
            t->scatter += t2 - t1;
            t->fly += t3 - t2;
            t->gather += t4 - t3;
        }
    }
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
    t->wall = MPI_Wtime() - start;
    MPI_Reduce(&fly_time, &t->fly_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    MPI_Reduce(&fly_time, &t->fly_sum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
    npgpe_destroy(h);
    free(thetas);
    free(rets);
    free(ids);
    free(my_thetas);
    free(my_rets);
    free(counts);
    free(displs);
    free(counts6);
    free(displs6);
    return go ? 0 : 1;
}

static int write_trajectory(const char *path, const double *trace, size_t iterations)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", path);
        return 1;
    }
    for (size_t it = 0; it < iterations; ++it) {
        fprintf(f, "%zu", it + 1);
        for (int i = 0; i < DIM; ++i)
            fprintf(f, " %a", trace[it * DIM + i]);
        fprintf(f, "\n");
    }
    return fclose(f) == 0 ? 0 : 1;
}

int main(int argc, char **argv)
{
    unsigned long long batch = 64, iterations = 2, seed = 1;
    int check = 0, serial = 0;
    const char *trajectory = NULL;
    for (int i = 1; i < argc; ++i) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (strcmp(argv[i], "--batch") == 0)
            bad = parse_count(argv[i], v, 4, 1u << 20, &batch), ++i;
        else if (strcmp(argv[i], "--iterations") == 0)
            bad = parse_count(argv[i], v, 1, 100000, &iterations), ++i;
        else if (strcmp(argv[i], "--seed") == 0)
            bad = parse_count(argv[i], v, 0, UINT64_MAX, &seed), ++i;
        else if (strcmp(argv[i], "--trajectory") == 0 && v)
            trajectory = v, ++i;
        else if (strcmp(argv[i], "--check") == 0)
            check = 1;
        else if (strcmp(argv[i], "--serial") == 0)
            serial = 1;
        else {
            fprintf(stderr, "usage: mpirun -np K %s [--batch B] [--iterations I] [--seed S] [--check] "
                    "[--trajectory FILE]\n       %s --serial [--batch B] [--iterations I] [--seed S] "
                    "[--trajectory FILE]\n", argv[0], argv[0]);
            return strcmp(argv[i], "--help") == 0 ? 0 : 2;
        }
        if (bad)
            return 2;
    }
    const settings set = {(size_t)batch, (size_t)iterations, (uint64_t)seed};
    npgpe_quadrotor *q = NULL;
    if (npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L1) != NPGPE_OK) {
        fprintf(stderr, "npgpe_quadrotor_create failed\n");
        return 1;
    }
    double *trace = calloc(set.iterations * DIM, sizeof *trace);
    double *again = calloc(set.iterations * DIM, sizeof *again);
    if (!trace || !again)
        return 1;

    if (serial) {
        int rc = run_serial(&set, q, trace);
        if (rc == 0 && trajectory)
            rc = write_trajectory(trajectory, trace, set.iterations);
        if (rc == 0) {
            printf("serial: batch %zu, %zu iterations, seed %llu: mu = [", set.batch, set.iterations, seed);
            for (int i = 0; i < DIM; ++i)
                printf("%s%.9g", i ? ", " : "", trace[(set.iterations - 1) * DIM + i]);
            printf("]\n");
        }
        npgpe_quadrotor_destroy(q);
        return rc;
    }

    MPI_Init(&argc, &argv);
    int rank, ranks;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    timings t;
    int rc = run_mpi(&set, q, trace, &t);
    if (rank == 0 && rc == 0) {
        const double n = (double)set.iterations;
        printf("mpi: %d ranks, batch %zu, %zu iterations, seed %llu\n", ranks, set.batch, set.iterations, seed);
        printf("  per iteration: %.4f s wall; rank 0: optimizer %.6f s, scatter %.6f s, flying %.4f s, "
               "gather (with the wait for the slowest rank) %.4f s\n",
               t.wall / n, t.optimizer / n, t.scatter / n, t.fly / n, t.gather / n);
        printf("  flying per rank per iteration: max %.4f s, mean %.4f s (balance %.3f)\n", t.fly_max / n,
               t.fly_sum / ranks / n, t.fly_sum / ranks / t.fly_max);
        printf("  sent per step: %zu bytes of policies scattered, %zu bytes of returns gathered\n",
               set.batch * DIM * sizeof(double), set.batch * sizeof(double));
        printf("  mu = [");
        for (int i = 0; i < DIM; ++i)
            printf("%s%.9g", i ? ", " : "", trace[(set.iterations - 1) * DIM + i]);
        printf("]\n");
        printf("summary\t%d\t%zu\t%zu\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\n", ranks, set.batch,
               set.iterations, t.wall / n, t.optimizer / n, t.scatter / n, t.gather / n, t.fly_max / n,
               t.fly_sum / ranks / n);
        if (trajectory)
            rc = write_trajectory(trajectory, trace, set.iterations);
        if (rc == 0 && check) {
            rc = run_serial(&set, q, again);
            const int same = rc == 0 && memcmp(trace, again, set.iterations * DIM * sizeof *trace) == 0;
            printf("  check: the %d-rank mu trajectory %s the single-process one (%zu steps)\n", ranks,
                   same ? "is bit-identical to" : "DIFFERS from", set.iterations);
            rc = same ? 0 : 1;
        }
    }
    MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
    npgpe_quadrotor_destroy(q);
    free(trace);
    free(again);
    MPI_Finalize();
    return rc;
}
