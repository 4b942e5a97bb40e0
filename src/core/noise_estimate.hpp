// The standard deviation of the return noise, pooled over the recent
// regression fits: each fit's residual variance s_k^2 with its n_k - p
// degrees of freedom enters
//   s^2 = sum_k w^(age_k) dof_k s_k^2 / sum_k w^(age_k) dof_k,
// so that it follows a noise level that changes along the run (and the model
// misfit of a non-quadratic J, which shrinks with sigma, fades) while a few
// fits with small dof do not make it jump. Repeated evaluations of one
// candidate mean measure the noise alone, without the misfit: once there are
// any, their pooled variance (weight 0.9 per search of age) is the estimate.
#pragma once

#include <cmath>
#include <cstddef>

namespace libnpgpe {

class NoiseEstimate {
public:
    static constexpr double forget = 0.5, forget_replicates = 0.9;

    // One fit's residual sd and its degrees of freedom (0: nothing learnt).
    void observe_residuals(double sd, std::size_t dof) noexcept { pool(sum_, dof_, forget, sd, dof); }
    // The sum of squared deviations of m repeated returns of one point.
    void observe_replicates(double sum_sq, std::size_t m) noexcept
    {
        if (m >= 2)
            pool(rep_sum_, rep_dof_, forget_replicates, std::sqrt(sum_sq / static_cast<double>(m - 1)), m - 1);
    }
    bool known() const noexcept { return dof_ > 0.0 || rep_dof_ > 0.0; }
    double sd() const noexcept
    {
        return rep_dof_ > 0.0 ? std::sqrt(rep_sum_ / rep_dof_) : dof_ > 0.0 ? std::sqrt(sum_ / dof_) : 0.0;
    }

    template <class Io>
    void fields(Io &io)
    {
        io.f64("sum", sum_);
        io.f64("dof", dof_);
        io.f64("rep_sum", rep_sum_);
        io.f64("rep_dof", rep_dof_);
    }
    const char *check() const noexcept
    {
        const bool ok = sum_ >= 0.0 && dof_ >= 0.0 && std::isfinite(dof_) && rep_sum_ >= 0.0 &&
                        rep_dof_ >= 0.0 && std::isfinite(rep_dof_);
        return ok ? nullptr : "noise estimate out of range";
    }

private:
    static void pool(double &sum, double &dof, double w, double sd, std::size_t n) noexcept
    {
        if (n == 0 || !std::isfinite(sd))
            return;
        sum = w * sum + static_cast<double>(n) * sd * sd;
        dof = w * dof + static_cast<double>(n);
    }
    double sum_ = 0.0, dof_ = 0.0;         // residuals of the fits
    double rep_sum_ = 0.0, rep_dof_ = 0.0; // repeated candidate evaluations
};

} // namespace libnpgpe
