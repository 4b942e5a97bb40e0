// The discrete-time LQR of Section V-A with a linear gain u = K x, and its
// return J(K) = -sum_{t<T} gamma^t (x_t^T Q x_t + u_t^T R u_t), by rollout and
// in closed form. Returns beyond the double range saturate at -DBL_MAX.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "core/error.hpp"

namespace libnpgpe::models {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using RowMajorMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

struct LqrProblem {
    static constexpr std::size_t max_dim = 1000;

    Matrix A, B, Q, R;
    Vector x0;
    double gamma = 1.0;
    std::size_t horizon = 1;

    // NPGPE_OK if the arguments of npgpe_lqr_create make a problem, else
    // NPGPE_EINVAL and why not in err.
    static npgpe_status check(std::size_t n, std::size_t m, const double *A, const double *B,
                              const double *Q, const double *R, const double *x0, double gamma,
                              std::size_t horizon, Error &err);
    LqrProblem(std::size_t n, std::size_t m, const double *A, const double *B, const double *Q,
               const double *R, const double *x0, double gamma, std::size_t horizon);

    std::size_t n() const { return std::size_t(A.rows()); }
    std::size_t m() const { return std::size_t(B.cols()); }

    // The gain K (m x n) of m*n row-major doubles, as the C API passes it.
    Matrix gain(const double *K) const;

    // The rollout of the gain K (m x n, row-major, finite), on the discounted
    // state z_t = gamma^(t/2) x_t, so that the weights cannot underflow against
    // a state that grows. Dot products over contiguous rows in the workspace
    // below: no allocation, and for small n and m none of the set-up cost of
    // Eigen's products.
    double rollout_return(const double *K) const;
    // -x0^T P_T x0, P_T by doubling over the binary digits of T.
    double closed_form_return(const Matrix &K) const;
    // The closed form and its gradient dJ/dK (m x n) by the adjoint recursion
    // V_t = M + F^T V_{t+1} F: dJ/dK = -2 sum_t (R K + sqrt(gamma) B^T V_{t+1} F) z_t z_t^T.
    double return_and_gradient(const Matrix &K, Matrix &grad) const;

private:
    std::vector<double> a_rows_, b_rows_; // A and B row-major, for the rollout's dot products
    // The rollout's state, input and next state: the problem's own, so one
    // problem serves one thread at a time (as the C handle documents).
    mutable Vector z_, u_, next_;
};

// M's entries row by row into out (M.size() doubles), as the C API returns them.
void write_row_major(const Matrix &M, double *out);

// -DBL_MAX for a return that left the double range (every intermediate is then
// non-finite: the inputs are finite and the rewards have one sign).
double saturate_return(double J);

} // namespace libnpgpe::models
