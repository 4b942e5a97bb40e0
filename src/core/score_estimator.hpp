// Streaming score-function estimate of Eq. (2) of the paper,
//   E = (1/N) sum_n w_n (R_n - b),   optimal b* = sum R |w|^2 / sum |w|^2,
// for w = g (the gradient, with b = b_grad*) or w = G (the Hessian, with
// b = b_H*, Theorem IV.1), with the standard error of every entry of E. Only
// running sums are kept: O(size of w) memory whatever N.
//
// The baseline may come from other samples than the estimate's own (the
// other half of a double-sampled batch, fed through add_to_baseline): b is
// then independent of the samples it corrects and E is unbiased, where a
// baseline estimated from the same samples shrinks E by O(1/N).
//
// Returns enter centred and scaled as ReturnScale keeps them (R - R_0, times
// 2^-exponent), so identical returns sum to exactly zero and no finite return
// can overflow the sums, nor their squares.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "npgpe.h"

#include "core/return_scale.hpp"

namespace libnpgpe {

template <class Block> // Eigen::VectorXd or Eigen::MatrixXd
class ScoreEstimator {
public:
    template <class... Size>
    explicit ScoreEstimator(Size... size)
        : sum_wR_(size...), sum_w_(size...), sum_w2_(size...), sum_w2R_(size...), sum_w2RR_(size...)
    {
        reset();
    }

    void reset() noexcept
    {
        sum_wR_.setZero();
        sum_w_.setZero();
        sum_w2_.setZero();
        sum_w2R_.setZero();
        sum_w2RR_.setZero();
        sum_Rww_ = sum_ww_ = sum_Rww_other_ = sum_ww_other_ = 0.0;
        scale_.reset();
        n_ = n_other_ = 0;
    }

    // A sample of the estimate: its score term w and its return. Of a
    // Hessian term (symmetric) only the upper triangle enters the sums; the
    // estimate and its errors mirror it.
    void add(const Block &w, double ret) noexcept
    {
        const double ww = w.squaredNorm();
        const double r = admit(ret, ww);
        if constexpr (symmetric) {
            for (Eigen::Index j = 0, d = w.cols(); j < d; ++j)
                accumulate(w.data(), j * d, j * d + j + 1, r);
        } else {
            accumulate(w.data(), 0, w.size(), r);
        }
        sum_Rww_ += r * ww;
        sum_ww_ += ww;
        ++n_;
    }

    // A sample that only informs the baseline: ww = |w|^2 of its score term.
    void add_to_baseline(double ww, double ret) noexcept
    {
        const double r = admit(ret, ww);
        sum_Rww_other_ += r * ww;
        sum_ww_other_ += ww;
        ++n_other_;
    }

    std::size_t count() const noexcept { return n_; }
    // The estimate and its standard errors are in units of 2^exponent().
    int exponent() const noexcept { return scale_.exponent(); }

    // Writes (1/N) sum w (R - b), scaled by 2^-exponent, to out and returns
    // the baseline b itself. With `split`, the optimal baseline comes from
    // the samples given to add_to_baseline (from the estimate's own if there
    // were none).
    double estimate(npgpe_baseline baseline, bool split, Block &out) const noexcept
    {
        const double b = scaled_baseline(baseline, split);
        const double inv_n = n_ ? 1.0 / static_cast<double>(n_) : 0.0;
        for_each_entry([&](Eigen::Index i) { out.data()[i] = (sum_wR_.data()[i] - b * sum_w_.data()[i]) * inv_n; });
        mirror(out);
        return optimal(baseline, split) ? std::ldexp(b, scale_.exponent()) + scale_.reference() : 0.0;
    }

    // The standard error of each entry of estimate(baseline, split), in its
    // units: sqrt(s^2 / N) with s^2 the sample variance of w (R - b). +inf
    // when fewer than two samples make the estimate.
    void standard_errors(npgpe_baseline baseline, bool split, Block &se) const noexcept
    {
        if (n_ < 2) {
            se.setConstant(std::numeric_limits<double>::infinity());
            return;
        }
        const double b = scaled_baseline(baseline, split), n = static_cast<double>(n_);
        for_each_entry([&](Eigen::Index i) {
            // sum (w (r - b))^2 and sum w (r - b), then the sample variance.
            const double sq = sum_w2RR_.data()[i] - 2.0 * b * sum_w2R_.data()[i] + b * b * sum_w2_.data()[i];
            const double s = sum_wR_.data()[i] - b * sum_w_.data()[i];
            const double var = (sq - s * (s / n)) / (n - 1.0);
            se.data()[i] = var > 0.0 ? std::sqrt(var / n) : 0.0;
        });
        mirror(se);
    }

    // The running sums (core/checkpoint_io.hpp), `extent` naming the size of
    // the score term; the variance and baseline-split sums are listed apart
    // since format version 2 stores them later in the blob.
    template <class Io>
    void fields(Io &io, const char *extent)
    {
        io.count("n", n_);
        scale_.fields(io, ReturnScale::exponent_first);
        io.f64("sum_Rww", sum_Rww_);
        io.f64("sum_ww", sum_ww_);
        io.f64s("sum_wR", sum_wR_, extent);
        io.f64s("sum_w", sum_w_, extent);
    }
    template <class Io>
    void variance_fields(Io &io, const char *extent)
    {
        io.count("n_other", n_other_);
        io.f64("sum_Rww_other", sum_Rww_other_);
        io.f64("sum_ww_other", sum_ww_other_);
        io.f64s("sum_w2", sum_w2_, extent);
        io.f64s("sum_w2R", sum_w2R_, extent);
        io.f64s("sum_w2RR", sum_w2RR_, extent);
    }

    // After a load: nullptr if the sums are those of n samples of the
    // estimate and n_other of the baseline only, else what is wrong.
    const char *check(std::size_t n, std::size_t n_other) const noexcept
    {
        if (n_ != n || !scale_.valid(n + n_other_) || !std::isfinite(sum_Rww_) || !(sum_ww_ >= 0.0) ||
            !std::isfinite(sum_ww_) || !sum_wR_.allFinite() || !sum_w_.allFinite() ||
            (n == 0 && !(sum_Rww_ == 0.0 && sum_ww_ == 0.0 && sum_wR_.isZero(0.0) && sum_w_.isZero(0.0))))
            return "running sums do not match the returns told";
        if (n_other_ != n_other || !std::isfinite(sum_Rww_other_) || !(sum_ww_other_ >= 0.0) ||
            !std::isfinite(sum_ww_other_) || !sum_w2R_.allFinite() || !sum_w2RR_.allFinite() ||
            !sum_w2_.allFinite() || (sum_w2_.array() < 0.0).any() || (sum_w2RR_.array() < 0.0).any() ||
            (n_other == 0 && !(sum_Rww_other_ == 0.0 && sum_ww_other_ == 0.0)))
            return "variance or baseline sums do not match the returns told";
        return nullptr;
    }

private:
    static constexpr bool symmetric = Block::ColsAtCompileTime != 1;

    // All sums over entries [begin, end) of w in one pass, with one read of
    // w and no expression set-up, which is most of a tell at small d.
    void accumulate(const double *__restrict x, Eigen::Index begin, Eigen::Index end, double r) noexcept
    {
        double *__restrict wr = sum_wR_.data(), *__restrict s = sum_w_.data();
        double *__restrict s2 = sum_w2_.data(), *__restrict s2r = sum_w2R_.data(),
                           *__restrict s2rr = sum_w2RR_.data();
        const double rr = r * r;
        for (Eigen::Index i = begin; i < end; ++i) {
            const double xi = x[i], x2 = xi * xi;
            wr[i] += r * xi;
            s[i] += xi;
            s2[i] += x2;
            s2r[i] += r * x2;
            s2rr[i] += rr * x2;
        }
    }

    // f(i) for the index i of every entry the sums hold (the upper triangle
    // of a Hessian, column-major).
    template <class F>
    void for_each_entry(F &&f) const noexcept
    {
        if constexpr (symmetric) {
            for (Eigen::Index j = 0, d = sum_wR_.cols(); j < d; ++j)
                for (Eigen::Index i = j * d, end = j * d + j + 1; i < end; ++i)
                    f(i);
        } else {
            for (Eigen::Index i = 0, m = sum_wR_.size(); i < m; ++i)
                f(i);
        }
    }

    static void mirror(Block &a) noexcept
    {
        if constexpr (symmetric)
            for (Eigen::Index j = 0, d = a.cols(); j < d; ++j)
                for (Eigen::Index i = j + 1; i < d; ++i)
                    a(i, j) = a(j, i);
    }

    // Admits a return with the largest factor `ww` it is multiplied by in a
    // sum and returns it scaled; rescales the sums first if it must.
    double admit(double ret, double ww) noexcept
    {
        if (const int k = scale_.admit(ret, ww, n_ + n_other_)) {
            const double f = std::ldexp(1.0, -k);
            sum_wR_ *= f;
            sum_w2R_ *= f;
            sum_w2RR_ *= f * f;
            sum_Rww_ *= f;
            sum_Rww_other_ *= f;
        }
        return scale_.scaled(ret);
    }

    bool optimal(npgpe_baseline baseline, bool split) const noexcept
    {
        return baseline == NPGPE_BASELINE_OPTIMAL && (split && sum_ww_other_ > 0.0 ? true : sum_ww_ > 0.0);
    }

    // b - R_0 in scaled units: without a baseline R_0 is put back.
    double scaled_baseline(npgpe_baseline baseline, bool split) const noexcept
    {
        if (!optimal(baseline, split))
            return -std::ldexp(scale_.reference(), -scale_.exponent());
        return split && sum_ww_other_ > 0.0 ? sum_Rww_other_ / sum_ww_other_ : sum_Rww_ / sum_ww_;
    }

    Block sum_wR_, sum_w_;               // the estimate
    Block sum_w2_, sum_w2R_, sum_w2RR_;  // its variance: sums of w^2, w^2 r, w^2 r^2
    double sum_Rww_, sum_ww_;            // the optimal baseline from the estimate's samples
    double sum_Rww_other_, sum_ww_other_; // and from the other samples
    ReturnScale scale_;
    std::size_t n_, n_other_;
};

using GradientEstimator = ScoreEstimator<Eigen::VectorXd>;
using HessianEstimator = ScoreEstimator<Eigen::MatrixXd>;

} // namespace libnpgpe
