// A proposal for src/core/symmetric_eigen.cpp, measured by bench_optimizer
// beside the Jacobi solver it would replace: the same algorithm as Eigen's
// SelfAdjointEigenSolver (Householder tridiagonalization, then implicit QL
// with the eigenvectors accumulated; tred2 and tql2 of EISPACK, after the
// public-domain JAMA), but in workspace allocated once, so that compute()
// allocates nothing. It is as fast as Eigen's solver, and 1.5x (d = 6) to
// 11x (d = 100) faster than the cyclic Jacobi sweeps. To adopt it, keep
// SymmetricEigen's interface and its unit-scale prologue (the power-of-two
// scaling of 52c8818) and replace the sweeps by tred2() and tql2() below;
// compute() returns false also if QL does not converge (60 iterations per
// eigenvalue; two or three are usual).
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <limits>

class TridiagonalQL {
public:
    explicit TridiagonalQL(Eigen::Index n) : v_(n, n), d_(n), e_(n) {}
    // Decomposes the symmetric part of A; false if A is not finite or QL does not converge.
    bool compute(const Eigen::MatrixXd &A) noexcept
    {
        const Eigen::Index n = v_.rows();
        for (Eigen::Index j = 0; j < n; ++j)
            for (Eigen::Index i = 0; i <= j; ++i)
                v_(i, j) = v_(j, i) = 0.5 * (A(i, j) + A(j, i));
        if (!v_.allFinite())
            return false;
        if (n == 1) {
            d_[0] = v_(0, 0);
            v_(0, 0) = 1.0;
            return true;
        }
        tred2();
        return tql2();
    }
    const Eigen::VectorXd &eigenvalues() const noexcept { return d_; }
    const Eigen::MatrixXd &eigenvectors() const noexcept { return v_; }

private:
    void tred2() noexcept
    {
        const Eigen::Index n = v_.rows();
        Eigen::MatrixXd &V = v_;
        double *d = d_.data(), *e = e_.data();
        for (Eigen::Index j = 0; j < n; ++j)
            d[j] = V(n - 1, j);
        for (Eigen::Index i = n - 1; i > 0; --i) {
            double scale = 0.0, h = 0.0;
            for (Eigen::Index k = 0; k < i; ++k)
                scale += std::fabs(d[k]);
            if (scale == 0.0) {
                e[i] = d[i - 1];
                for (Eigen::Index j = 0; j < i; ++j) {
                    d[j] = V(i - 1, j);
                    V(i, j) = 0.0;
                    V(j, i) = 0.0;
                }
            } else {
                for (Eigen::Index k = 0; k < i; ++k) {
                    d[k] /= scale;
                    h += d[k] * d[k];
                }
                double f = d[i - 1];
                double g = std::sqrt(h);
                if (f > 0)
                    g = -g;
                e[i] = scale * g;
                h -= f * g;
                d[i - 1] = f - g;
                for (Eigen::Index j = 0; j < i; ++j)
                    e[j] = 0.0;
                for (Eigen::Index j = 0; j < i; ++j) {
                    f = d[j];
                    V(j, i) = f;
                    g = e[j] + V(j, j) * f;
                    const double *vj = &V(0, j);
                    for (Eigen::Index k = j + 1; k <= i - 1; ++k) {
                        g += vj[k] * d[k];
                        e[k] += vj[k] * f;
                    }
                    e[j] = g;
                }
                f = 0.0;
                for (Eigen::Index j = 0; j < i; ++j) {
                    e[j] /= h;
                    f += e[j] * d[j];
                }
                const double hh = f / (h + h);
                for (Eigen::Index j = 0; j < i; ++j)
                    e[j] -= hh * d[j];
                for (Eigen::Index j = 0; j < i; ++j) {
                    f = d[j];
                    g = e[j];
                    double *vj = &V(0, j);
                    for (Eigen::Index k = j; k <= i - 1; ++k)
                        vj[k] -= (f * e[k] + g * d[k]);
                    d[j] = V(i - 1, j);
                    V(i, j) = 0.0;
                }
            }
            d[i] = h;
        }
        for (Eigen::Index i = 0; i < n - 1; ++i) {
            V(n - 1, i) = V(i, i);
            V(i, i) = 1.0;
            const double h = d[i + 1];
            if (h != 0.0) {
                const double *vi1 = &V(0, i + 1);
                for (Eigen::Index k = 0; k <= i; ++k)
                    d[k] = vi1[k] / h;
                for (Eigen::Index j = 0; j <= i; ++j) {
                    double *vj = &V(0, j);
                    double g = 0.0;
                    for (Eigen::Index k = 0; k <= i; ++k)
                        g += vi1[k] * vj[k];
                    for (Eigen::Index k = 0; k <= i; ++k)
                        vj[k] -= g * d[k];
                }
            }
            for (Eigen::Index k = 0; k <= i; ++k)
                V(k, i + 1) = 0.0;
        }
        for (Eigen::Index j = 0; j < n; ++j) {
            d[j] = V(n - 1, j);
            V(n - 1, j) = 0.0;
        }
        V(n - 1, n - 1) = 1.0;
        e[0] = 0.0;
    }

    bool tql2() noexcept
    {
        const Eigen::Index n = v_.rows();
        double *d = d_.data(), *e = e_.data();
        for (Eigen::Index i = 1; i < n; ++i)
            e[i - 1] = e[i];
        e[n - 1] = 0.0;
        double f = 0.0, tst1 = 0.0;
        const double eps = std::numeric_limits<double>::epsilon();
        for (Eigen::Index l = 0; l < n; ++l) {
            tst1 = std::fmax(tst1, std::fabs(d[l]) + std::fabs(e[l]));
            Eigen::Index m = l;
            while (m < n - 1 && std::fabs(e[m]) > eps * tst1)
                ++m;
            if (m > l) {
                int iter = 0;
                do {
                    if (++iter > 60)
                        return false;
                    double g = d[l];
                    double p = (d[l + 1] - g) / (2.0 * e[l]);
                    double r = std::hypot(p, 1.0);
                    if (p < 0)
                        r = -r;
                    d[l] = e[l] / (p + r);
                    d[l + 1] = e[l] * (p + r);
                    const double dl1 = d[l + 1];
                    double h = g - d[l];
                    for (Eigen::Index i = l + 2; i < n; ++i)
                        d[i] -= h;
                    f += h;
                    p = d[m];
                    double c = 1.0, c2 = c, c3 = c, s = 0.0, s2 = 0.0;
                    const double el1 = e[l + 1];
                    for (Eigen::Index i = m - 1; i >= l; --i) {
                        c3 = c2;
                        c2 = c;
                        s2 = s;
                        g = c * e[i];
                        h = c * p;
                        r = std::hypot(p, e[i]);
                        e[i + 1] = s * r;
                        s = e[i] / r;
                        c = p / r;
                        p = c * d[i] - s * g;
                        d[i + 1] = h + s * (c * g + s * d[i]);
                        double *__restrict vi = &v_(0, i), *__restrict vi1 = &v_(0, i + 1);
                        for (Eigen::Index k = 0; k < n; ++k) {
                            const double t = vi1[k];
                            vi1[k] = s * vi[k] + c * t;
                            vi[k] = c * vi[k] - s * t;
                        }
                    }
                    p = -s * s2 * c3 * el1 * e[l] / dl1;
                    e[l] = s * p;
                    d[l] = c * p;
                } while (std::fabs(e[l]) > eps * tst1);
            }
            d[l] += f;
            e[l] = 0.0;
        }
        return true;
    }

    Eigen::MatrixXd v_;
    Eigen::VectorXd d_, e_;
};
