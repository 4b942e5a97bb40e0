// The estimates a batch gives the step (npgpe_estimator), one strategy per
// value: the score estimator of Eq. (2) with its baselines, and the
// least-squares quadratic fit, which falls back to the score estimator when
// its design is degenerate (under sample reuse: to the least Frobenius norm
// interpolant of fewer than p samples, core/min_norm_fit.hpp, or else to
// another batch). Both write the same workspaces and leave the
// update rule (PGPE, natural, Newton) to the engine.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "npgpe.h"
#include "core/gaussian.hpp"
#include "core/noise_estimate.hpp"
#include "core/regression_estimator.hpp"
#include "core/sample_ring.hpp"
#include "core/score_estimator.hpp"
#include "core/work_budget.hpp"

namespace libnpgpe {

// The estimates of a batch: the gradient and Hessian (in units of 2^e_grad
// and 2^e_hess of Estimate) and their standard errors (+inf: unknown).
// Allocated once, with the engine.
struct EstimateBuffers {
    Eigen::VectorXd grad, grad_se;
    Eigen::MatrixXd hess, hess_se; // 0 x 0 without a Hessian

    void allocate(Eigen::Index dim, Eigen::Index hessian_dim)
    {
        grad.setZero(dim);
        grad_se.setZero(dim);
        hess.setZero(hessian_dim, hessian_dim);
        hess_se.setZero(hessian_dim, hessian_dim);
    }
};

// What a strategy reads and writes, lent by the engine for one call.
struct EstimatorInputs {
    const Gaussian &dist;
    GradientEstimator &grad;
    HessianEstimator &hess;
    RegressionEstimator &regr;
    const SampleRing &ring; // capacity 0: no sample reuse
    NoiseEstimate &noise;
    npgpe_baseline gradient_baseline, hessian_baseline;
    bool hessian; // Newton: a Hessian is estimated
    bool split;   // split baselines
    double reuse_radius;
    // Outputs: the estimates, and the fit's curvature factor of sigma's
    // noise floor.
    EstimateBuffers &out;
    Eigen::VectorXd &floor_factor;
    // The last step's Hessian (theta units, unscaled), from which a fit
    // from fewer than p reused samples changes least; null: none.
    const Eigen::MatrixXd *prior_hessian = nullptr;
};

struct Estimate {
    int e_grad = 0, e_hess = 0;
    double b_grad = 0.0, b_hess = 0.0; // the baselines used
    bool regression = false;           // from the fit (else from Eq. (2))
    unsigned flags = 0;                // NPGPE_FLAG_SCORE_FALLBACK
};

class Estimator {
public:
    enum class Result { ok, more_samples };
    virtual ~Estimator() = default;
    // more_samples: the ring of reused samples holds too few near the mean
    // to determine the model; the batch should be asked again from here.
    virtual Result estimate(EstimatorInputs &in, Estimate &out) const noexcept = 0;
};

// The strategy of an estimator value (never null).
const Estimator &estimator(npgpe_estimator e) noexcept;

// The regression strategy's costly part under a work budget
// (NPGPE_OPTION_STEP_WORK): true once it is done, and its estimate() then
// finds it prepared; false when the budget ran out first.
bool prepare_regression(EstimatorInputs &in, WorkBudget &budget) noexcept;

} // namespace libnpgpe
