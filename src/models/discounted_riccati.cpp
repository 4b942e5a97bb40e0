#include "models/discounted_riccati.hpp"

#include <cmath>

namespace libnpgpe::models {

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
    bool converged = false;
    for (int it = 0; it < 100 && !converged; ++it) {
        const Eigen::PartialPivLU<Matrix> W(I + G * H);
        const Matrix WA = W.solve(Ak), WG = W.solve(G);
        const Matrix Hn = H + Ak.transpose() * H * WA;
        G = (G + Ak * WG * Ak.transpose()).eval();
        G = (0.5 * (G + G.transpose())).eval();
        Ak = (Ak * WA).eval();
        if (!Hn.allFinite() || !G.allFinite() || !Ak.allFinite())
            return sol;
        // Quadratic convergence: a change at rounding level means the error is far below it.
        converged = (Hn - H).norm() <= 1e-13 * Hn.norm() || Ak.norm() == 0.0;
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
    return sol;
}

} // namespace libnpgpe::models
