// The cyclic Jacobi solver libnpgpe used before the tridiagonal QL of
// src/core/symmetric_eigen.cpp, kept here only as a timed alternative in
// bench_optimizer: allocation-free too, but O(sweeps d^3), so slower at every
// d measured (tests/bench/RESULTS.md).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

class CyclicJacobi {
public:
    explicit CyclicJacobi(Eigen::Index dim) : a_(dim, dim), v_(dim, dim), lambda_(dim) {}

    // Decomposes the symmetric part of A. Returns false if A is not finite.
    bool compute(const Eigen::MatrixXd &A) noexcept;

    const Eigen::VectorXd &eigenvalues() const noexcept { return lambda_; }
    const Eigen::MatrixXd &eigenvectors() const noexcept { return v_; }

private:
    void rotate(Eigen::Index p, Eigen::Index q) noexcept;

    Eigen::MatrixXd a_, v_;
    Eigen::VectorXd lambda_;
};

inline bool CyclicJacobi::compute(const Eigen::MatrixXd &A) noexcept
{
    const Eigen::Index n = a_.rows();
    for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = 0; i <= j; ++i) // halves first: no overflow near DBL_MAX
            a_(i, j) = a_(j, i) = 0.5 * A(i, j) + 0.5 * A(j, i);
    if (!a_.allFinite())
        return false;
    // Work at unit scale: the squares in the norms below would overflow for
    // entries above ~1e154 and vanish below ~1e-154, stopping the sweeps
    // before any rotation. A power of two is exact, so the decomposition of
    // 2^k A is exactly that of A with its eigenvalues times 2^k.
    const double largest = n > 0 ? a_.cwiseAbs().maxCoeff() : 0.0;
    const int shift = largest > 0.0 ? std::ilogb(largest) : 0;
    if (shift != 0)
        a_ = a_.unaryExpr([shift](double x) { return std::ldexp(x, -shift); });
    v_.setIdentity();
    const double scale = a_.norm();
    const double tol = std::numeric_limits<double>::epsilon() * scale;
    for (int sweep = 0; sweep < 100 && scale > 0.0; ++sweep) {
        double off = 0.0;
        for (Eigen::Index q = 1; q < n; ++q)
            off += a_.col(q).head(q).squaredNorm();
        if (std::sqrt(2.0 * off) <= tol)
            break;
        for (Eigen::Index p = 0; p < n; ++p)
            for (Eigen::Index q = p + 1; q < n; ++q)
                if (a_(p, q) != 0.0)
                    rotate(p, q);
    }
    lambda_ = a_.diagonal().unaryExpr([shift](double x) { return std::ldexp(x, shift); });
    return true;
}

// One Jacobi rotation annihilating a(p, q) (Golub & Van Loan, Alg. 8.5.1).
inline void CyclicJacobi::rotate(Eigen::Index p, Eigen::Index q) noexcept
{
    const Eigen::Index n = a_.rows();
    const double tau = (a_(q, q) - a_(p, p)) / (2.0 * a_(p, q));
    const double t = std::fabs(tau) > 1e150
                         ? 0.5 / tau
                         : (tau >= 0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1.0 + tau * tau));
    const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
    for (Eigen::Index k = 0; k < n; ++k) { // A <- A J
        const double akp = a_(k, p), akq = a_(k, q);
        a_(k, p) = c * akp - s * akq;
        a_(k, q) = s * akp + c * akq;
    }
    for (Eigen::Index k = 0; k < n; ++k) { // A <- J^T A
        const double apk = a_(p, k), aqk = a_(q, k);
        a_(p, k) = c * apk - s * aqk;
        a_(q, k) = s * apk + c * aqk;
    }
    a_(p, q) = a_(q, p) = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) { // V <- V J
        const double vkp = v_(k, p), vkq = v_(k, q);
        v_(k, p) = c * vkp - s * vkq;
        v_(k, q) = s * vkp + c * vkq;
    }
}
