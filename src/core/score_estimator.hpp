// Streaming score-function estimate of Eq. (2) of the paper,
//   E = (1/N) sum_n w_n (R_n - b),   optimal b* = sum R |w|^2 / sum |w|^2,
// for w = g (the gradient, with b = b_grad*) or w = G (the Hessian, with
// b = b_H*, Theorem IV.1). Only running sums are kept: O(size of w) memory
// whatever N.
//
// Returns enter as R - R_0, R_0 the first return of the batch: the optimal
// baseline makes the estimate invariant to that shift, and centring keeps the
// sums exact when returns are equal (identical returns give exactly zero).
// Sums weighted by R are stored multiplied by 2^-exponent; the exponent grows
// (and those sums are rescaled exactly, by a power of two) whenever a return
// could otherwise overflow them, so any finite return is accepted.
#pragma once

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "npgpe.h"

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
        ref_ = 0.0;
        n_ = 0;
        exponent_ = 0;
    }

    void add(const Block &w, double ret) noexcept
    {
        if (n_ == 0)
            ref_ = ret;
        const double ww = w.squaredNorm();
        // Both finite, so a comparison does what fmax would, without the libm call.
        const double size = std::fabs(ret) > std::fabs(ref_) ? std::fabs(ret) : std::fabs(ref_);
        const int k = shift_needed(size, ww > 1.0 ? ww : 1.0);
        if (k > 0) {
            exponent_ += k;
            sum_wR_ *= std::ldexp(1.0, -k);
            sum_Rww_ = std::ldexp(sum_Rww_, -k);
        }
        // ldexp(x, 0) is x: skip the two libm calls in the common unscaled case.
        const double r = exponent_ == 0 ? ret - ref_
                                        : std::ldexp(ret, -exponent_) - std::ldexp(ref_, -exponent_);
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
    int exponent() const noexcept { return exponent_; }

    // Writes (1/N) sum w (R - b), scaled by 2^-exponent, to out and returns
    // the baseline b itself.
    double estimate(npgpe_baseline baseline, Block &out) const noexcept
    {
        const bool optimal = baseline == NPGPE_BASELINE_OPTIMAL && sum_ww_ > 0.0;
        // b - R_0 in scaled units: without a baseline R_0 is put back.
        const double b = optimal ? sum_Rww_ / sum_ww_ : -std::ldexp(ref_, -exponent_);
        const double inv_n = n_ ? 1.0 / static_cast<double>(n_) : 0.0;
        out = (sum_wR_ - b * sum_w_) * inv_n;
        return optimal ? std::ldexp(b, exponent_) + ref_ : 0.0;
    }

private:
    // The power of two by which the R-weighted sums must shrink so that adding
    // a centred return of magnitude <= 2 * size, times weight (>= 1), as one
    // more sample stays below 2^1000.
    int shift_needed(double size, double weight) const noexcept
    {
        if (size == 0.0)
            return 0;
        // Fast exact answer far below the bound: then ilogb(size) + ilogb(weight)
        // + ilogb(n + 1) + 4 <= 399 + 399 + 64 + 4 < 1000 <= exponent_ + 1000.
        if (exponent_ >= 0 && size < 0x1p400 && weight < 0x1p400)
            return 0;
        const int bound = std::ilogb(size) + std::ilogb(weight) +
                          std::ilogb(static_cast<double>(n_ + 1)) + 4;
        const int excess = bound - exponent_ - 1000;
        return excess > 0 ? excess : 0;
    }

    Block sum_wR_, sum_w_;
    double sum_Rww_, sum_ww_;
    double ref_; // R_0
    std::size_t n_;
    int exponent_;
};

using GradientEstimator = ScoreEstimator<Eigen::VectorXd>;
using HessianEstimator = ScoreEstimator<Eigen::MatrixXd>;

} // namespace libnpgpe
