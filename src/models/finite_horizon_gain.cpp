#include "models/finite_horizon_gain.hpp"

#include <algorithm>
#include <cmath>

#include "models/discounted_riccati.hpp"

namespace libnpgpe::models {

namespace {

// The scalar search (documented in npgpe_models.h): a grid of
// min(grid_per_step T + grid_base, grid_max) points, refined to
// |dtheta| <= refine_tol (1 + |theta|).
constexpr double grid_per_step = 64.0;
constexpr double grid_base = 2048.0;
constexpr double grid_max = 32768.0;
constexpr double refine_tol = 1e-13;
constexpr int golden_iterations = 200;

// Newton's method: stopped when |grad| <= stationary_tol |J| / (1 + |K|), or,
// with no representable ascent left, accepted when |grad| <= rounding_tol |J| / (1 + |K|).
constexpr int newton_iterations = 200;
constexpr double stationary_tol = 1e-11;
constexpr double rounding_tol = 1e-7;
constexpr double hessian_step = 1e-5;   // relative step of the central differences
constexpr double eigen_floor = 1e-10;   // smallest |eigenvalue| kept, relative to the largest
constexpr double eigen_floor_abs = 1e-300; // and absolute, for a Hessian that is zero
constexpr int line_search_halvings = 60;
constexpr double armijo = 1e-4;         // sufficient increase of the line search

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
        std::size_t(std::min<double>(grid_per_step * double(lqr.horizon) + grid_base, grid_max));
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
        while (hi - lo > refine_tol * (1.0 + std::fabs(lo))) {
            const double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi)
                break;
            (scalar_slope(lqr, mid) > 0.0 ? lo : hi) = mid;
        }
        best = 0.5 * (lo + hi);
    } else {
        // No sign change resolvable (a flat cell): golden section on J itself.
        const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
        for (int it = 0; it < golden_iterations && hi - lo > refine_tol * (1.0 + std::fabs(lo)); ++it) {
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
    for (int it = 0; it < newton_iterations; ++it) {
        const double scale = std::fabs(J) / (1.0 + K.norm());
        if (g.norm() <= stationary_tol * scale || g.norm() == 0.0) {
            converged = true;
            break;
        }
        // Hessian by central differences of the analytic gradient.
        for (Eigen::Index j = 0; j < p; ++j) {
            const double h = hessian_step * (1.0 + std::fabs(K.data()[j]));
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
        const Vector lam = eig.eigenvalues().cwiseAbs().cwiseMax(eigen_floor * top + eigen_floor_abs);
        const Vector gv = flat(g);
        const Vector d = eig.eigenvectors() * ((eig.eigenvectors().transpose() * gv).cwiseQuotient(lam));
        const double slope = gv.dot(d);
        double alpha = 1.0;
        bool moved = false;
        for (int ls = 0; ls < line_search_halvings; ++ls, alpha *= 0.5) {
            Matrix Kn = K;
            flat(Kn) += alpha * d;
            Matrix gn;
            const double Jn = lqr.return_and_gradient(Kn, gn);
            if (Jn >= J + armijo * alpha * slope && Jn > J) {
                moved = true;
                K = Kn;
                J = Jn;
                g = gn;
                break;
            }
        }
        if (!moved) {
            // No representable ascent left: accept when the gradient is at rounding level.
            converged = g.norm() <= rounding_tol * scale;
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

GainSearch finite_horizon_gain(const LqrProblem &lqr)
{
    // The Riccati gain is optimal over an infinite horizon: the natural start
    // for a long one, and a stabilizing gain for a short one.
    const RiccatiSolution ric = discounted_riccati(lqr);
    const Matrix start = ric.ok ? ric.K : Matrix::Zero(Eigen::Index(lqr.m()), Eigen::Index(lqr.n()));
    if (lqr.x0.isZero(0.0)) { // J = 0 for every gain
        GainSearch any;
        any.ok = true;
        any.K = start;
        return any;
    }
    if (lqr.n() == 1 && lqr.m() == 1)
        return scalar_gain(lqr);
    return newton_gain(lqr, start);
}

} // namespace libnpgpe::models
