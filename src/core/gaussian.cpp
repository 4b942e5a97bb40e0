#include "core/gaussian.hpp"

namespace libnpgpe {

// Plain loops here and below: called once per ask or tell, at the small d of
// policy search, where Eigen's expression set-up costs as much as the
// arithmetic. Per element the operations are those of the Eigen expressions.
void Gaussian::theta(const Eigen::Ref<const Eigen::VectorXd> &z, double sign, double *out) const noexcept
{
    const double *m = mu.data(), *s = sigma.data(), *zz = z.data();
    for (Eigen::Index i = 0, d = dim(); i < d; ++i)
        out[i] = m[i] + sign * (s[i] * zz[i]);
}

void Gaussian::grad_log_density(const Eigen::Ref<const Eigen::VectorXd> &z,
                                Eigen::Ref<Eigen::VectorXd> g) const noexcept
{
    const double *s = sigma.data(), *zz = z.data();
    double *gg = g.data();
    for (Eigen::Index i = 0, d = dim(); i < d; ++i)
        gg[i] = zz[i] / s[i];
}

namespace {

// G(:, j) = w w_j for the columns j = first .. d-1, column `first` at `cols`;
// w may lie in a column before first.
void outer_columns(Eigen::Index d, Eigen::Index ld, Eigen::Index first, const double *__restrict w,
                   double *__restrict cols) noexcept
{
    for (Eigen::Index j = first; j < d; ++j) {
        const double wj = w[j];
        double *__restrict col = cols + (j - first) * ld;
        for (Eigen::Index i = 0; i < d; ++i)
            col[i] = w[i] * wj;
    }
}

} // namespace

void Gaussian::hessian_log_term(const Eigen::Ref<const Eigen::VectorXd> &z,
                                Eigen::Ref<Eigen::MatrixXd> G) const noexcept
{
    // G = w w^T - diag(1 / sigma^2) with w = z ./ sigma: d divisions rather
    // than d^2 (they dominated a Hessian tell), and G exactly symmetric. w
    // lives on the stack for small d, else in column 0 of G, written last.
    constexpr Eigen::Index small = 64;
    const Eigen::Index d = dim(), ld = G.outerStride();
    const double *zz = z.data(), *s = sigma.data();
    double *g = G.data();
    if (d <= small) {
        double w[small];
        for (Eigen::Index i = 0; i < d; ++i)
            w[i] = zz[i] / s[i];
        outer_columns(d, ld, 0, w, g);
    } else {
        for (Eigen::Index i = 0; i < d; ++i)
            g[i] = zz[i] / s[i];
        outer_columns(d, ld, 1, g, g + ld);
        const double w0 = g[0];
        for (Eigen::Index i = 0; i < d; ++i)
            g[i] *= w0;
    }
    for (Eigen::Index j = 0; j < d; ++j)
        g[j * ld + j] -= 1.0 / (s[j] * s[j]);
}

double Gaussian::grad_log_density_norm2(const Eigen::Ref<const Eigen::VectorXd> &z) const noexcept
{
    double s2 = 0.0;
    for (Eigen::Index i = 0, d = dim(); i < d; ++i) {
        const double u = z[i] / sigma[i];
        s2 += u * u;
    }
    return s2;
}

double Gaussian::hessian_log_term_norm2(const Eigen::Ref<const Eigen::VectorXd> &z) const noexcept
{
    // |G|^2 = sum_i (u_i^2 - 1/sigma_i^2)^2 + sum_{i != j} u_i^2 u_j^2, u = z ./ sigma,
    // the off-diagonal part as (sum u^2)^2 - sum u^4: every term is non-negative.
    double diag = 0.0, s2 = 0.0, s4 = 0.0;
    for (Eigen::Index i = 0, d = dim(); i < d; ++i) {
        const double u = z[i] / sigma[i], u2 = u * u, e = u2 - 1.0 / (sigma[i] * sigma[i]);
        diag += e * e;
        s2 += u2;
        s4 += u2 * u2;
    }
    const double off = s2 * s2 - s4;
    return diag + (off > 0.0 ? off : 0.0);
}

} // namespace libnpgpe
