// Streaming score-function estimate of Eq. (2) of the paper,
//   E = (1/N) sum_n w_n (R_n - b),   optimal b* = sum R |w|^2 / sum |w|^2,
// for w = g (the gradient, with b = b_grad*) or w = G (the Hessian, with
// b = b_H*, Theorem IV.1). Only running sums are kept: O(size of w) memory
// whatever N.
//
// Returns enter centred and scaled as ReturnScale keeps them (R - R_0, times
// 2^-exponent), so identical returns sum to exactly zero and no finite return
// can overflow the sums.
#pragma once

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "npgpe.h"

#include "core/return_scale.hpp"

namespace libnpgpe {

template <class Block> // Eigen::VectorXd or Eigen::MatrixXd
class ScoreEstimator {
    friend class Checkpoint; // serializes the running sums (core/checkpoint.hpp)

public:
    template <class... Size>
    explicit ScoreEstimator(Size... size) : sum_wR_(size...), sum_w_(size...) { reset(); }

    void reset() noexcept
    {
        sum_wR_.setZero();
        sum_w_.setZero();
        sum_Rww_ = sum_ww_ = 0.0;
        scale_.reset();
        n_ = 0;
    }

    void add(const Block &w, double ret) noexcept
    {
        const double ww = w.squaredNorm();
        if (const int k = scale_.admit(ret, ww > 1.0 ? ww : 1.0, n_)) {
            sum_wR_ *= std::ldexp(1.0, -k);
            sum_Rww_ = std::ldexp(sum_Rww_, -k);
        }
        const double r = scale_.scaled(ret);
        // Both sums in one pass over w: per element the same operations as two
        // Eigen expressions (so the same bits), with one read of w instead of
        // two and no expression set-up, which is most of a tell at small d.
        double *__restrict wr = sum_wR_.data(), *__restrict s = sum_w_.data();
        const double *__restrict x = w.data();
        for (Eigen::Index i = 0, m = w.size(); i < m; ++i) {
            wr[i] += r * x[i];
            s[i] += x[i];
        }
        sum_Rww_ += r * ww;
        sum_ww_ += ww;
        ++n_;
    }

    std::size_t count() const noexcept { return n_; }
    // The estimate is in units of 2^exponent().
    int exponent() const noexcept { return scale_.exponent(); }

    // Writes (1/N) sum w (R - b), scaled by 2^-exponent, to out and returns
    // the baseline b itself.
    double estimate(npgpe_baseline baseline, Block &out) const noexcept
    {
        const bool optimal = baseline == NPGPE_BASELINE_OPTIMAL && sum_ww_ > 0.0;
        // b - R_0 in scaled units: without a baseline R_0 is put back.
        const double b = optimal ? sum_Rww_ / sum_ww_ : -std::ldexp(scale_.reference(), -scale_.exponent());
        const double inv_n = n_ ? 1.0 / static_cast<double>(n_) : 0.0;
        out = (sum_wR_ - b * sum_w_) * inv_n;
        return optimal ? std::ldexp(b, scale_.exponent()) + scale_.reference() : 0.0;
    }

private:
    Block sum_wR_, sum_w_;
    double sum_Rww_, sum_ww_;
    ReturnScale scale_;
    std::size_t n_;
};

using GradientEstimator = ScoreEstimator<Eigen::VectorXd>;
using HessianEstimator = ScoreEstimator<Eigen::MatrixXd>;

} // namespace libnpgpe
