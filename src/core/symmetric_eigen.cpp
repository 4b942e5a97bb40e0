#include "core/symmetric_eigen.hpp"

#include <cmath>
#include <limits>

namespace libnpgpe {

namespace {

// sqrt(x^2 + y^2) from correctly rounded operations only, so that every
// platform gets the same bits (libm's hypot differs in its last ones, and
// costs a tenth of the QL sweep at d = 100): directly where the squares
// neither overflow nor lose digits to underflow, scaled by the larger
// magnitude elsewhere.
inline double norm2(double x, double y) noexcept
{
    constexpr double low = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
    constexpr double high = 0.5 * std::numeric_limits<double>::max();
    const double s = x * x + y * y;
    if (s > low && s < high)
        return std::sqrt(s);
    if (std::isnan(x) || std::isnan(y))
        return x + y;
    const double m = std::fmax(std::fabs(x), std::fabs(y));
    if (!(m > 0.0) || !std::isfinite(m))
        return m;
    const double a = x / m, b = y / m;
    return m * std::sqrt(a * a + b * b);
}

} // namespace

bool SymmetricEigen::compute(const Eigen::MatrixXd &A) noexcept
{
    WorkBudget all = WorkBudget::unlimited();
    begin(A, all);
    return advance(all) == Progress::done;
}

void SymmetricEigen::begin(const Eigen::MatrixXd &A, WorkBudget &budget) noexcept
{
    const Eigen::Index n = v_.rows();
    budget.spend(double(n) * double(n));
    for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = 0; i <= j; ++i) // halves first: no overflow near DBL_MAX
            v_(i, j) = v_(j, i) = 0.5 * A(i, j) + 0.5 * A(j, i);
    if (!v_.allFinite()) {
        stage_ = Stage::failed;
        return;
    }
    // Work at unit scale: the squares of the Householder norms and the shifts
    // would overflow for entries above ~1e154 and lose the small ones below
    // ~1e-154. A power of two is exact, so the decomposition of 2^k A is
    // exactly that of A with its eigenvalues times 2^k.
    const double largest = n > 0 ? v_.cwiseAbs().maxCoeff() : 0.0;
    shift_ = largest > 0.0 ? std::ilogb(largest) : 0;
    if (shift_ != 0) {
        const int shift = shift_;
        v_ = v_.unaryExpr([shift](double x) { return std::ldexp(x, -shift); });
    }
    if (n <= 1) {
        if (n == 1) {
            lambda_[0] = v_(0, 0);
            v_(0, 0) = 1.0;
        }
        finish();
        return;
    }
    for (Eigen::Index j = 0; j < n; ++j)
        lambda_[j] = v_(n - 1, j);
    stage_ = Stage::reduce;
    i_ = n - 1;
}

Progress SymmetricEigen::advance(WorkBudget &budget) noexcept
{
    const Eigen::Index n = v_.rows();
    for (;;) {
        switch (stage_) {
        case Stage::done:
            return Progress::done;
        case Stage::failed:
            return Progress::failed;
        case Stage::reduce:
        case Stage::accumulate:
        case Stage::ql:
            break;
        }
        if (budget.spent())
            return Progress::running;
        if (stage_ == Stage::reduce) {
            reduce(i_);
            budget.spend(2.0 * double(i_) * double(i_));
            if (--i_ == 0)
                stage_ = Stage::accumulate;
        } else if (stage_ == Stage::accumulate) {
            accumulate(i_);
            budget.spend(2.0 * double(i_ + 1) * double(i_ + 1));
            if (++i_ == n - 1)
                begin_ql();
        } else if (!ql_piece(budget)) {
            stage_ = Stage::failed;
        }
    }
}

void SymmetricEigen::finish() noexcept
{
    if (shift_ != 0) {
        const int shift = shift_;
        lambda_ = lambda_.unaryExpr([shift](double x) { return std::ldexp(x, shift); });
    }
    stage_ = Stage::done;
}

// Householder reduction to tridiagonal form, the transformations accumulated in
// v_: on return lambda_ holds the diagonal and e_[1..n-1] the sub-diagonal.
// One column of the reduction, i from n - 1 down to 1.
void SymmetricEigen::reduce(Eigen::Index i) noexcept
{
    Eigen::MatrixXd &V = v_;
    double *d = lambda_.data(), *e = e_.data();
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

// The accumulation of the transformations, column i from 0 to n - 2.
void SymmetricEigen::accumulate(Eigen::Index i) noexcept
{
    const Eigen::Index n = v_.rows();
    Eigen::MatrixXd &V = v_;
    double *d = lambda_.data();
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

// The end of the reduction, and the start of implicit QL with Wilkinson
// shifts on the tridiagonal form, the rotations applied to v_.
void SymmetricEigen::begin_ql() noexcept
{
    const Eigen::Index n = v_.rows();
    Eigen::MatrixXd &V = v_;
    double *d = lambda_.data(), *e = e_.data();
    for (Eigen::Index j = 0; j < n; ++j) {
        d[j] = V(n - 1, j);
        V(n - 1, j) = 0.0;
    }
    V(n - 1, n - 1) = 1.0;
    e[0] = 0.0;
    for (Eigen::Index i = 1; i < n; ++i)
        e[i - 1] = e[i];
    e[n - 1] = 0.0;
    f_ = tst1_ = 0.0;
    l_ = 0;
    iter_ = 0;
    stage_ = Stage::ql;
}

// One piece of QL: the search for eigenvalue l_'s block, or one iteration on
// it; the last eigenvalue found finishes the decomposition.
bool SymmetricEigen::ql_piece(WorkBudget &budget) noexcept
{
    const Eigen::Index n = v_.rows();
    double *d = lambda_.data(), *e = e_.data();
    const double eps = std::numeric_limits<double>::epsilon();
    const Eigen::Index l = l_;
    if (iter_ == 0) {
        tst1_ = std::fmax(tst1_, std::fabs(d[l]) + std::fabs(e[l]));
        Eigen::Index m = l;
        while (m < n - 1 && std::fabs(e[m]) > eps * tst1_)
            ++m;
        m_ = m;
        budget.spend(double(m - l + 1));
    }
    const Eigen::Index m = m_;
    if (m > l) {
        if (++iter_ > 60)
            return false;
        double g = d[l];
        double p = (d[l + 1] - g) / (2.0 * e[l]);
        double r = norm2(p, 1.0);
        if (p < 0)
            r = -r;
        d[l] = e[l] / (p + r);
        d[l + 1] = e[l] * (p + r);
        const double dl1 = d[l + 1];
        double h = g - d[l];
        for (Eigen::Index i = l + 2; i < n; ++i)
            d[i] -= h;
        f_ += h;
        p = d[m];
        double c = 1.0, c2 = c, c3 = c, s = 0.0, s2 = 0.0;
        const double el1 = e[l + 1];
        for (Eigen::Index i = m - 1; i >= l; --i) {
            c3 = c2;
            c2 = c;
            s2 = s;
            g = c * e[i];
            h = c * p;
            r = norm2(p, e[i]);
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
        budget.spend(4.0 * double(n) * double(m - l));
        if (std::fabs(e[l]) > eps * tst1_)
            return true; // another iteration on this block
    }
    d[l] += f_;
    e[l] = 0.0;
    iter_ = 0;
    if (++l_ == n)
        finish();
    return true;
}

} // namespace libnpgpe
