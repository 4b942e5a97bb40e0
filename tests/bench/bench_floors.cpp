// The floors of bench_optimizer: the least work an ask, a tell and a step
// must do, timed with the library's own Eigen and GSL generator, and the
// library's eigensolver (compiled into this benchmark with the library's
// flags) beside Eigen's and the former Jacobi one.
#include "bench_floors.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <new>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "core/symmetric_eigen.hpp"
#include "cyclic_jacobi.hpp"

namespace {

// Keeps a result alive without a memory barrier per call.
volatile double sink;

} // namespace

struct bench_floor {
    Eigen::Index d;
    Eigen::MatrixXd z;       // d x pool standard normal vectors (the pending table's role)
    Eigen::VectorXd r;       // pool returns
    Eigen::MatrixXd sum_G;   // d x d accumulator of the rank-1 updates
    Eigen::VectorXd sum_g;   // d accumulator of the axpys
    Eigen::MatrixXd H;       // matrix to decompose
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> saes;
    libnpgpe::SymmetricEigen library;
    CyclicJacobi jacobi;

    bench_floor(Eigen::Index dim, Eigen::Index pool)
        : d(dim), z(dim, pool), r(pool), sum_G(Eigen::MatrixXd::Zero(dim, dim)),
          sum_g(Eigen::VectorXd::Zero(dim)), H(Eigen::MatrixXd::Identity(dim, dim)), saes(dim),
          library(dim), jacobi(dim)
    {
    }
};

template <class Solver>
static double time_decompositions(Solver &solver, const Eigen::MatrixXd &H, size_t count)
{
    const double t0 = bench_now();
    for (size_t n = 0; n < count; ++n) {
        solver.compute(H);
        sink = solver.eigenvalues()[0];
    }
    return bench_now() - t0;
}

extern "C" {

double bench_now(void)
{
    static const clockid_t id = [] {
        const char *c = std::getenv("BENCH_CLOCK");
        return c && std::strcmp(c, "wall") == 0 ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
    }();
    timespec ts;
    clock_gettime(id, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

bench_floor *bench_floor_create(size_t d, size_t pool, const double *z, const double *r)
{
    try {
        auto *f = new bench_floor(Eigen::Index(d), Eigen::Index(pool));
        f->z = Eigen::Map<const Eigen::MatrixXd>(z, Eigen::Index(d), Eigen::Index(pool));
        f->r = Eigen::Map<const Eigen::VectorXd>(r, Eigen::Index(pool));
        return f;
    } catch (...) {
        return nullptr;
    }
}

void bench_floor_destroy(bench_floor *f) { delete f; }

// sum_G += r_n z_n z_n^T: the d^2 multiply-adds of a Hessian tell.
double bench_floor_rank1(bench_floor *f, size_t count)
{
    const Eigen::Index pool = f->z.cols();
    const double t0 = bench_now();
    for (size_t n = 0; n < count; ++n) {
        const Eigen::Index k = Eigen::Index(n % size_t(pool));
        // The scalar on the right: Eigen copies a non-trivial left factor of an
        // outer product into a (heap) temporary.
        f->sum_G.noalias() += f->z.col(k) * (f->r[k] * f->z.col(k)).transpose();
    }
    const double t = bench_now() - t0;
    sink = f->sum_G(0, 0);
    return t;
}

// sum_g += r_n z_n: the d multiply-adds of a gradient tell, and of a PGPE step.
double bench_floor_axpy(bench_floor *f, size_t count)
{
    const Eigen::Index pool = f->z.cols();
    const double t0 = bench_now();
    for (size_t n = 0; n < count; ++n) {
        const Eigen::Index k = Eigen::Index(n % size_t(pool));
        f->sum_g.noalias() += f->r[k] * f->z.col(k);
    }
    const double t = bench_now() - t0;
    sink = f->sum_g[0];
    return t;
}

void bench_floor_set_matrix(bench_floor *f, const double *H)
{
    // Row-major in, symmetric: the layout does not matter.
    f->H = Eigen::Map<const Eigen::MatrixXd>(H, f->d, f->d);
}

// `count` decompositions of the matrix, eigenvectors included, by Eigen's
// SelfAdjointEigenSolver (constructed with its size; compute() still
// allocates), by the library's allocation-free QL solver and by the former
// allocation-free Jacobi one.
double bench_floor_eigen_saes(bench_floor *f, size_t count) { return time_decompositions(f->saes, f->H, count); }
double bench_floor_eigen_jacobi(bench_floor *f, size_t count) { return time_decompositions(f->jacobi, f->H, count); }
double bench_floor_eigen_library(bench_floor *f, size_t count) { return time_decompositions(f->library, f->H, count); }

// Largest difference between Eigen's sorted eigenvalues and the library's and
// Jacobi ones, and the library's reconstruction error |V diag(l) V^T - H|, all
// relative to the largest magnitude: every solver must decompose the same matrix.
double bench_floor_eigen_agreement(bench_floor *f)
{
    f->saes.compute(f->H);
    f->jacobi.compute(f->H);
    if (!f->library.compute(f->H))
        return 1.0;
    Eigen::VectorXd a = f->saes.eigenvalues(), b = f->jacobi.eigenvalues(), c = f->library.eigenvalues();
    std::sort(a.data(), a.data() + a.size());
    std::sort(b.data(), b.data() + b.size());
    std::sort(c.data(), c.data() + c.size());
    const double scale = std::max(a.cwiseAbs().maxCoeff(), 1e-300);
    const Eigen::MatrixXd &V = f->library.eigenvectors();
    const double back = (V * f->library.eigenvalues().asDiagonal() * V.transpose() - f->H).norm();
    return std::max({(a - b).cwiseAbs().maxCoeff() / scale, (a - c).cwiseAbs().maxCoeff() / scale,
                     back / (scale * double(f->d))});
}

} // extern "C"
