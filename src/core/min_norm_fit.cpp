#include "core/min_norm_fit.hpp"

#include <cmath>
#include <limits>

namespace libnpgpe {

namespace {

// The lower Cholesky factor of the leading n x n block of M, in place, by
// plain loops (Eigen's blocked factorization and products may take heap
// workspace at large sizes); whether M is positive definite with condition
// at most max_cond, judged by the factor's diagonal (a lower bound).
bool cholesky(Eigen::Ref<Eigen::MatrixXd> M, double max_cond) noexcept
{
    const Eigen::Index n = M.rows();
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
        double d = M(j, j);
        for (Eigen::Index k = 0; k < j; ++k)
            d -= M(j, k) * M(j, k);
        if (!(d > 0.0) || !std::isfinite(d))
            return false;
        const double l = std::sqrt(d);
        M(j, j) = l;
        lo = std::fmin(lo, l);
        hi = std::fmax(hi, l);
        for (Eigen::Index i = j + 1; i < n; ++i) {
            double s = M(i, j);
            for (Eigen::Index k = 0; k < j; ++k)
                s -= M(i, k) * M(j, k);
            M(i, j) = s / l;
        }
    }
    return hi * hi < max_cond * lo * lo;
}

// x = (F F^T)^-1 x for the lower factor F.
void solve_in_place(const Eigen::Ref<const Eigen::MatrixXd> &F, Eigen::Ref<Eigen::VectorXd> x) noexcept
{
    const Eigen::Index n = F.rows();
    for (Eigen::Index i = 0; i < n; ++i) {
        double s = x[i];
        for (Eigen::Index k = 0; k < i; ++k)
            s -= F(i, k) * x[k];
        x[i] = s / F(i, i);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
        double s = x[i];
        for (Eigen::Index k = i + 1; k < n; ++k)
            s -= F(k, i) * x[k];
        x[i] = s / F(i, i);
    }
}

} // namespace

MinNormFit::MinNormFit(Eigen::Index dim, Eigen::Index max_points)
    : dim_(dim), z_(dim, dim ? max_points : 0), r_(dim ? max_points : 0),
      B_(dim ? max_points : 0, dim ? max_points : 0), X_(dim ? max_points : 0, dim ? dim + 2 : 0),
      S_(dim ? dim + 2 : 0, dim ? dim + 2 : 0), g_(dim ? dim + 2 : 0), y_(dim ? max_points : 0), t_(dim)
{
}

void MinNormFit::add(const Eigen::Ref<const Eigen::VectorXd> &z, double r) noexcept
{
    if (static_cast<Eigen::Index>(n_) >= capacity())
        return;
    z_.col(static_cast<Eigen::Index>(n_)) = z;
    r_[static_cast<Eigen::Index>(n_)] = r;
    ++n_;
}

bool MinNormFit::solve(const Eigen::MatrixXd &C0, double &c, Eigen::VectorXd &b, Eigen::MatrixXd &C) noexcept
{
    WorkBudget all = WorkBudget::unlimited();
    begin(C0);
    return advance(all) == Progress::done && result(c, b, C);
}

void MinNormFit::begin(const Eigen::MatrixXd &C0) noexcept
{
    c0_ = &C0;
    next_ = kept_ = col_ = 0;
    stage_ = dim_ == 0 || n_ < min_points(static_cast<std::size_t>(dim_)) ? Stage::failed : Stage::factor;
}

Progress MinNormFit::advance(WorkBudget &budget) noexcept
{
    const Eigen::Index n = static_cast<Eigen::Index>(n_), m = dim_ + 2;
    for (;;) {
        if (stage_ == Stage::done)
            return Progress::done;
        if (stage_ == Stage::failed)
            return Progress::failed;
        if (budget.spent())
            return Progress::running;
        switch (stage_) {
        case Stage::factor:
            if (next_ < n) {
                budget.spend(double(kept_) * (double(dim_) + 0.5 * double(kept_)) + double(dim_));
                factor_point(next_++);
                break;
            }
            n_ = static_cast<std::size_t>(kept_);
            if (static_cast<std::size_t>(kept_) < min_points(static_cast<std::size_t>(dim_))) {
                stage_ = Stage::failed;
                break;
            }
            begin_solves();
            budget.spend(double(kept_) * double(m + dim_ * dim_));
            stage_ = Stage::solve;
            break;
        case Stage::solve: // the m columns of X, then y
            if (col_ < m)
                solve_in_place(B_.topLeftCorner(kept_, kept_), X_.topRows(kept_).col(col_));
            else
                solve_in_place(B_.topLeftCorner(kept_, kept_), y_.head(kept_));
            budget.spend(double(kept_) * double(kept_));
            if (++col_ > m)
                stage_ = Stage::finish;
            break;
        case Stage::finish:
            budget.spend(double(kept_) * double(m) * double(m));
            stage_ = finish() ? Stage::done : Stage::failed;
            break;
        case Stage::done:
        case Stage::failed:
            break;
        }
    }
}

// L_k = [1, z_k^T, |z_k|^2 / 2]; ell(k, i) = L_ki.
double MinNormFit::ell(Eigen::Index k, Eigen::Index i) const noexcept
{
    return i == 0 ? 1.0 : i <= dim_ ? z_(i - 1, k) : 0.5 * z_.col(k).squaredNorm();
}

// B = 1 + G + G.^2 / 4 + diag(G) diag(G)^T / 4 with G = Z^T Z, factorized row
// by row over the points newest first, each kept only if it is independent
// of those kept (pivot above max_condition^-1 of its diagonal): antithetic
// pairs beyond d, for one, repeat a gradient condition. The points kept move
// to the front; the others are dropped. This is point j's row.
void MinNormFit::factor_point(Eigen::Index j) noexcept
{
    const Eigen::Index kept = kept_;
    const auto zj = z_.col(j);
    const double gjj = zj.squaredNorm(), bjj = 1.0 + gjj + 0.5 * gjj * gjj;
    double pivot = bjj;
    for (Eigen::Index i = 0; i < kept; ++i) {
        const double g = z_.col(i).dot(zj);
        double s = 1.0 + g + 0.25 * g * g + 0.25 * z_.col(i).squaredNorm() * gjj;
        for (Eigen::Index k = 0; k < i; ++k)
            s -= B_(i, k) * B_(kept, k);
        B_(kept, i) = s / B_(i, i);
        pivot -= B_(kept, i) * B_(kept, i);
    }
    if (!(pivot * max_condition > bjj) || !std::isfinite(pivot))
        return;
    B_(kept, kept) = std::sqrt(pivot);
    if (kept != j) {
        z_.col(kept) = zj;
        r_[kept] = r_[j];
    }
    ++kept_;
}

// X = L; y = r less the prior's curvature.
void MinNormFit::begin_solves() noexcept
{
    const Eigen::Index m = dim_ + 2;
    for (Eigen::Index j = 0; j < kept_; ++j) {
        for (Eigen::Index i = 0; i < m; ++i)
            X_(j, i) = ell(j, i);
        t_.noalias() = *c0_ * z_.col(j);
        y_[j] = r_[j] - 0.5 * z_.col(j).dot(t_);
    }
}

// S = L^T B^-1 L = L^T X and the right-hand side L^T B^-1 r = L^T y, then
// g and mu = B^-1 (r - L g) = y - X g.
bool MinNormFit::finish() noexcept
{
    const Eigen::Index m = dim_ + 2;
    S_.setZero();
    g_.setZero();
    for (Eigen::Index k = 0; k < kept_; ++k)
        for (Eigen::Index i = 0; i < m; ++i) {
            const double l = ell(k, i);
            for (Eigen::Index j = 0; j <= i; ++j)
                S_(i, j) += l * X_(k, j);
            g_[i] += l * y_[k];
        }
    if (!cholesky(S_, max_condition))
        return false;
    solve_in_place(S_, g_);
    for (Eigen::Index k = 0; k < kept_; ++k)
        y_[k] -= X_.row(k).head(m).dot(g_);
    return true;
}

// C = C0 + alpha I + 1/2 sum mu_k z_k z_k^T.
bool MinNormFit::result(double &c, Eigen::VectorXd &b, Eigen::MatrixXd &C) const noexcept
{
    if (stage_ != Stage::done)
        return false;
    const Eigen::Index m = dim_ + 2;
    c = g_[0];
    b = g_.segment(1, dim_);
    C = *c0_;
    C.diagonal().array() += g_[m - 1];
    for (Eigen::Index k = 0; k < kept_; ++k)
        for (Eigen::Index j = 0; j < dim_; ++j)
            C.col(j) += (0.5 * y_[k] * z_(j, k)) * z_.col(k);
    return C.allFinite() && b.allFinite() && std::isfinite(c);
}

} // namespace libnpgpe
