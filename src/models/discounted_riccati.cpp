#include "models/discounted_riccati.hpp"

#include <cmath>

namespace libnpgpe::models {

// A change of H at rounding level: with quadratic convergence the error is far below it.
constexpr double converged_tol = 1e-13;

RiccatiSolution discounted_riccati(const LqrProblem &lqr)
{
    const double root = std::sqrt(lqr.gamma);
    const Eigen::Index n = lqr.A.rows();
    const Matrix Ad = root * lqr.A, Bd = root * lqr.B;
    const Matrix I = Matrix::Identity(n, n);

    Matrix Ak = Ad;
    Matrix G = Bd * lqr.R.llt().solve(Bd.transpose());
    Matrix H = lqr.Q;
    RiccatiSolution sol;
    sol.why = "the discounted Riccati equation has no stabilizing solution (doubling did not converge)";
    bool converged = false;
    for (int it = 0; it < max_doublings && !converged; ++it) {
        const Eigen::PartialPivLU<Matrix> W(I + G * H);
        const Matrix WA = W.solve(Ak), WG = W.solve(G);
        const Matrix Hn = H + Ak.transpose() * H * WA;
        G = (G + Ak * WG * Ak.transpose()).eval();
        G = (0.5 * (G + G.transpose())).eval();
        Ak = (Ak * WA).eval();
        if (!Hn.allFinite() || !G.allFinite() || !Ak.allFinite())
            return sol;
        converged = (Hn - H).norm() <= converged_tol * Hn.norm() || Ak.norm() == 0.0;
        H = 0.5 * (Hn + Hn.transpose());
    }
    if (!converged)
        return sol;
    sol.P = H;
    const Matrix S = lqr.R + Bd.transpose() * H * Bd;
    // K = -gamma (R + gamma B^T P B)^-1 B^T P A = -(R + Bd^T P Bd)^-1 Bd^T P Ad.
    sol.K = -S.llt().solve(Bd.transpose() * H * Ad);
    const Matrix F = Ad + Bd * sol.K;
    const double radius = F.eigenvalues().cwiseAbs().maxCoeff();
    sol.ok = sol.K.allFinite() && radius < 1.0;
    if (!sol.ok)
        sol.why = "the discounted Riccati equation has no stabilizing solution (its gain does not "
                  "stabilize sqrt(gamma) (A + B K))";
    else
        sol.why = "";
    return sol;
}

} // namespace libnpgpe::models
