/* The floors of bench_optimizer, timed in C++ with the library's Eigen and
 * eigensolver: each function returns the seconds `count` repetitions took. */
#ifndef BENCH_FLOORS_H
#define BENCH_FLOORS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds of CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID), so
 * that other processes on a shared machine do not count; with BENCH_CLOCK=wall
 * in the environment, CLOCK_MONOTONIC instead. */
double bench_now(void);

typedef struct bench_floor bench_floor;

/* d-dimensional work on a pool of `pool` vectors z (d x pool, column n at
 * z + n d) with returns r (pool). NULL when out of memory. */
bench_floor *bench_floor_create(size_t d, size_t pool, const double *z, const double *r);
void bench_floor_destroy(bench_floor *f);

double bench_floor_rank1(bench_floor *f, size_t count); /* S += r z z^T, d^2 multiply-adds */
double bench_floor_axpy(bench_floor *f, size_t count);  /* s += r z, d multiply-adds */

/* The d x d symmetric matrix the eigensolvers decompose. */
void bench_floor_set_matrix(bench_floor *f, const double *H);
double bench_floor_eigen_saes(bench_floor *f, size_t count);   /* Eigen::SelfAdjointEigenSolver */
double bench_floor_eigen_library(bench_floor *f, size_t count); /* libnpgpe's SymmetricEigen (QL) */
double bench_floor_eigen_jacobi(bench_floor *f, size_t count);  /* cyclic_jacobi.hpp, the former one */
double bench_floor_eigen_agreement(bench_floor *f);

#ifdef __cplusplus
}
#endif

#endif /* BENCH_FLOORS_H */
