#include "models/lqr_problem.hpp"

#include <cfloat>
#include <cmath>
#include <utility>

namespace libnpgpe::models {

namespace {

bool finite(const double *v, std::size_t n)
{
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            return false;
    return true;
}

// What Q and R may deviate from their properties, relative to their largest entry.
constexpr double symmetry_tol = 1e-12;
constexpr double semidefinite_tol = 1e-12; // Q's smallest eigenvalue may be this far below 0
constexpr double definite_tol = 1e-14;     // R's smallest eigenvalue must exceed this

bool symmetric(const Matrix &S)
{
    const double tol = symmetry_tol * S.cwiseAbs().maxCoeff();
    return (S - S.transpose()).cwiseAbs().maxCoeff() <= tol;
}

double min_eigenvalue(const Matrix &S)
{
    return Eigen::SelfAdjointEigenSolver<Matrix>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

// sum_i x_i y_i: every product of the rollout is one of these, over contiguous rows.
inline double dot(const double *__restrict x, const double *__restrict y, std::size_t n) noexcept
{
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        s += x[i] * y[i];
    return s;
}

// v^T S v for S symmetric n x n (its columns are its rows).
inline double quadratic_form(const double *S, const double *v, std::size_t n) noexcept
{
    double s = 0.0;
    for (std::size_t j = 0; j < n; ++j)
        s += v[j] * dot(S + j * n, v, n);
    return s;
}

} // namespace

double saturate_return(double J) { return std::isfinite(J) ? J : -DBL_MAX; }

npgpe_status LqrProblem::check(std::size_t n, std::size_t m, const double *A, const double *B,
                                const double *Q, const double *R, const double *x0, double gamma,
                                std::size_t horizon, Error &err)
{
    if (n < 1 || n > max_dim)
        return err.fail(NPGPE_EINVAL, "n (states) = %zu must lie in [1, %zu]", n, max_dim);
    if (m < 1 || m > max_dim)
        return err.fail(NPGPE_EINVAL, "m (inputs) = %zu must lie in [1, %zu]", m, max_dim);
    const struct {
        const double *p;
        std::size_t count;
        const char *null, *not_finite;
    } arrays[] = {{A, n * n, "A is NULL", "A has a non-finite entry"},
                  {B, n * m, "B is NULL", "B has a non-finite entry"},
                  {Q, n * n, "Q is NULL", "Q has a non-finite entry"},
                  {R, m * m, "R is NULL", "R has a non-finite entry"},
                  {x0, n, "x0 is NULL", "x0 has a non-finite entry"}};
    for (const auto &a : arrays) {
        if (!a.p)
            return err.fail(NPGPE_EINVAL, "%s", a.null);
        if (!finite(a.p, a.count))
            return err.fail(NPGPE_EINVAL, "%s", a.not_finite);
    }
    if (!(gamma >= 0.0 && gamma <= 1.0))
        return err.fail(NPGPE_EINVAL, "gamma = %g must lie in [0, 1]", gamma);
    if (horizon < 1)
        return err.fail(NPGPE_EINVAL, "the horizon must be >= 1");
    const Matrix q = RowMajorMap(Q, Eigen::Index(n), Eigen::Index(n));
    const Matrix r = RowMajorMap(R, Eigen::Index(m), Eigen::Index(m));
    if (!symmetric(q))
        return err.fail(NPGPE_EINVAL, "Q is not symmetric");
    if (!symmetric(r))
        return err.fail(NPGPE_EINVAL, "R is not symmetric");
    if (min_eigenvalue(q) < -semidefinite_tol * q.cwiseAbs().maxCoeff())
        return err.fail(NPGPE_EINVAL, "Q is not positive semi-definite");
    if (!(min_eigenvalue(r) > definite_tol * r.cwiseAbs().maxCoeff()))
        return err.fail(NPGPE_EINVAL, "R is not positive definite");
    return NPGPE_OK;
}

LqrProblem::LqrProblem(std::size_t n, std::size_t m, const double *a, const double *b,
                       const double *q, const double *r, const double *x, double g,
                       std::size_t T)
    : A(RowMajorMap(a, Eigen::Index(n), Eigen::Index(n))),
      B(RowMajorMap(b, Eigen::Index(n), Eigen::Index(m))),
      Q(RowMajorMap(q, Eigen::Index(n), Eigen::Index(n))),
      R(RowMajorMap(r, Eigen::Index(m), Eigen::Index(m))),
      x0(Eigen::Map<const Vector>(x, Eigen::Index(n))), gamma(g), horizon(T),
      a_rows_(a, a + n * n), b_rows_(b, b + n * m), z_(Eigen::Index(n)), u_(Eigen::Index(m)),
      next_(Eigen::Index(n))
{
    // Only the symmetric parts enter the quadratic forms; make them exact.
    Q = (0.5 * (Q + Q.transpose())).eval();
    R = (0.5 * (R + R.transpose())).eval();
}

Matrix LqrProblem::gain(const double *K) const
{
    return RowMajorMap(K, Eigen::Index(m()), Eigen::Index(n()));
}

void write_row_major(const Matrix &M, double *out)
{
    for (Eigen::Index i = 0; i < M.rows(); ++i)
        for (Eigen::Index j = 0; j < M.cols(); ++j)
            out[i * M.cols() + j] = M(i, j);
}

double LqrProblem::rollout_return(const double *K) const
{
    const double root = std::sqrt(gamma);
    if (n() == 1 && m() == 1) { // the paper's case: the same operations without the loops
        const double a = A(0, 0), b = B(0, 0), q = Q(0, 0), r = R(0, 0), k = K[0];
        double z = x0[0], J = 0.0;
        for (std::size_t t = 0; t < horizon; ++t) {
            const double u = k * z;
            J -= z * (q * z) + u * (r * u);
            if (!std::isfinite(J))
                return -DBL_MAX;
            z = root * (a * z + b * u);
        }
        return saturate_return(J);
    }
    const std::size_t n = this->n(), m = this->m(), T = horizon;
    const double *a = a_rows_.data(), *b = b_rows_.data(), *q = Q.data(), *r = R.data();
    double *z = z_.data(), *u = u_.data(), *next = next_.data();
    for (std::size_t i = 0; i < n; ++i)
        z[i] = x0[Eigen::Index(i)];
    double J = 0.0;
    for (std::size_t t = 0; t < T; ++t) {
        for (std::size_t i = 0; i < m; ++i) // u = K z
            u[i] = dot(K + i * n, z, n);
        J -= quadratic_form(q, z, n) + quadratic_form(r, u, m);
        if (!std::isfinite(J))
            return -DBL_MAX;
        for (std::size_t i = 0; i < n; ++i) // sqrt(gamma) (A z + B u)
            next[i] = root * (dot(a + i * n, z, n) + dot(b + i * m, u, m));
        std::swap(z, next);
    }
    return saturate_return(J);
}

double LqrProblem::closed_form_return(const Matrix &K) const
{
    const Matrix F = std::sqrt(gamma) * (A + B * K);
    const Matrix M = Q + K.transpose() * R * K;
    const Eigen::Index nn = A.rows();
    Matrix S = Matrix::Zero(nn, nn);    // S_k = sum_{t<k} F^t^T M F^t
    Matrix Fk = Matrix::Identity(nn, nn); // F^k
    int top = 63;
    while (top > 0 && !((horizon >> top) & 1u))
        --top;
    for (int bit = top; bit >= 0; --bit) {
        S += Fk.transpose() * S * Fk; // k -> 2k
        Fk = (Fk * Fk).eval();
        if ((horizon >> bit) & 1u) {  // k -> k + 1
            S = (M + F.transpose() * S * F).eval();
            Fk = (F * Fk).eval();
        }
        if (!S.allFinite())
            return -DBL_MAX;
    }
    return saturate_return(-x0.dot(S * x0));
}

double LqrProblem::return_and_gradient(const Matrix &K, Matrix &grad) const
{
    const double root = std::sqrt(gamma);
    const Matrix F = root * (A + B * K);
    const Matrix M = Q + K.transpose() * R * K;
    const Matrix RK = R * K;
    const Matrix rootBt = root * B.transpose();
    Matrix Z(A.rows(), Eigen::Index(horizon)); // z_t = F^t x0, one per column
    Z.col(0) = x0;
    for (Eigen::Index t = 1; t < Eigen::Index(horizon); ++t)
        Z.col(t).noalias() = F * Z.col(t - 1);
    Matrix V = Matrix::Zero(A.rows(), A.rows()); // V_T = 0
    grad = Matrix::Zero(K.rows(), K.cols());
    Matrix G(K.rows(), K.cols());
    for (Eigen::Index t = Eigen::Index(horizon) - 1; t >= 0; --t) {
        G.noalias() = RK;
        G.noalias() += rootBt * V * F;
        grad.noalias() -= 2.0 * (G * Z.col(t)) * Z.col(t).transpose();
        V = (M + F.transpose() * V * F).eval();
    }
    return saturate_return(-x0.dot(V * x0));
}

} // namespace libnpgpe::models
