#include "models/finite_horizon_gain.hpp"

#include <algorithm>
#include <cmath>

namespace libnpgpe::models {

namespace {

double scalar_return(const LqrProblem &lqr, double theta)
{
    return lqr.closed_form_return(Matrix::Constant(1, 1, theta));
}

double scalar_slope(const LqrProblem &lqr, double theta)
{
    Matrix g;
    lqr.return_and_gradient(Matrix::Constant(1, 1, theta), g);
    return g(0, 0);
}

// Every maximizer lies in |theta| <= |A/B|: the t = 0 term alone, Q + R theta^2,
// exceeds the whole cost of the deadbeat gain -A/B outside it.
GainSearch scalar_gain(const LqrProblem &lqr)
{
    GainSearch res;
    const double a = lqr.A(0, 0), b = lqr.B(0, 0);
    if (b == 0.0 || a == 0.0) { // the gain only adds R theta^2
        res.ok = true;
        res.K = Matrix::Zero(1, 1);
        return res;
    }
    const double bound = std::fabs(a / b);
    const std::size_t points =
        std::size_t(std::min<double>(64.0 * double(lqr.horizon) + 2048.0, 32768.0));
    const double step = 2.0 * bound / double(points - 1);
    double best = -bound, best_J = scalar_return(lqr, best);
    for (std::size_t i = 1; i < points; ++i) {
        const double th = -bound + step * double(i);
        const double J = scalar_return(lqr, th);
        if (J > best_J) {
            best_J = J;
            best = th;
        }
    }
    // The maximizer of the grid's best cell: J' > 0 on its left, < 0 on its right.
    double lo = best - step, hi = best + step;
    if (scalar_slope(lqr, lo) > 0.0 && scalar_slope(lqr, hi) < 0.0) {
        while (hi - lo > 1e-13 * (1.0 + std::fabs(lo))) {
            const double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi)
                break;
            (scalar_slope(lqr, mid) > 0.0 ? lo : hi) = mid;
        }
        best = 0.5 * (lo + hi);
    } else {
        // No sign change resolvable (a flat cell): golden section on J itself.
        const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
        for (int it = 0; it < 200 && hi - lo > 1e-13 * (1.0 + std::fabs(lo)); ++it) {
            const double c = hi - ratio * (hi - lo), d = lo + ratio * (hi - lo);
            if (scalar_return(lqr, c) > scalar_return(lqr, d))
                hi = d;
            else
                lo = c;
        }
        best = 0.5 * (lo + hi);
    }
    res.ok = true;
    res.K = Matrix::Constant(1, 1, best);
    return res;
}

Eigen::Map<Vector> flat(Matrix &K) { return Eigen::Map<Vector>(K.data(), K.size()); }

GainSearch newton_gain(const LqrProblem &lqr, const Matrix &start)
{
    GainSearch res;
    Matrix K = start, g, gp, gm;
    double J = lqr.return_and_gradient(K, g);
    if (!g.allFinite()) {
        res.why = "the start gain has no finite return";
        return res;
    }
    const Eigen::Index p = K.size();
    Matrix H(p, p);
    bool converged = false;
    for (int it = 0; it < 200; ++it) {
        const double scale = std::fabs(J) / (1.0 + K.norm());
        if (g.norm() <= 1e-11 * scale || g.norm() == 0.0) {
            converged = true;
            break;
        }
        // Hessian by central differences of the analytic gradient.
        for (Eigen::Index j = 0; j < p; ++j) {
            const double h = 1e-5 * (1.0 + std::fabs(K.data()[j]));
            Matrix Kp = K, Km = K;
            Kp.data()[j] += h;
            Km.data()[j] -= h;
            lqr.return_and_gradient(Kp, gp);
            lqr.return_and_gradient(Km, gm);
            H.col(j) = (flat(gp) - flat(gm)) / (2.0 * h);
        }
        const Matrix Hs = 0.5 * (H + H.transpose());
        if (!Hs.allFinite()) {
            res.why = "the Hessian of the closed form is not finite";
            return res;
        }
        // Ascent-safe modification: eigenvalues replaced by -max(|lambda|, delta).
        const Eigen::SelfAdjointEigenSolver<Matrix> eig(Hs);
        const double top = eig.eigenvalues().cwiseAbs().maxCoeff();
        const Vector lam = eig.eigenvalues().cwiseAbs().cwiseMax(1e-10 * top + 1e-300);
        const Vector gv = flat(g);
        const Vector d = eig.eigenvectors() * ((eig.eigenvectors().transpose() * gv).cwiseQuotient(lam));
        const double slope = gv.dot(d);
        double alpha = 1.0;
        bool moved = false;
        for (int ls = 0; ls < 60; ++ls, alpha *= 0.5) {
            Matrix Kn = K;
            flat(Kn) += alpha * d;
            Matrix gn;
            const double Jn = lqr.return_and_gradient(Kn, gn);
            if (Jn >= J + 1e-4 * alpha * slope && Jn > J) {
                moved = true;
                K = Kn;
                J = Jn;
                g = gn;
                break;
            }
        }
        if (!moved) {
            // No representable ascent left: accept when the gradient is at rounding level.
            converged = g.norm() <= 1e-7 * scale;
            break;
        }
    }
    if (!converged) {
        // Over short horizons the supremum can lie at an infinite gain (a flat ridge).
        res.why = "Newton's method on the closed form did not converge (the maximum may not "
                  "be attained at a finite gain)";
        return res;
    }
    res.ok = true;
    res.K = K;
    return res;
}

} // namespace

GainSearch finite_horizon_gain(const LqrProblem &lqr, const Matrix &start)
{
    if (lqr.n() == 1 && lqr.m() == 1)
        return scalar_gain(lqr);
    return newton_gain(lqr, start);
}

} // namespace libnpgpe::models
