// The standard deviation of the return noise, pooled over the recent
// regression fits: each fit's residual variance s_k^2 with its n_k - p
// degrees of freedom enters
//   s^2 = sum_k w^(age_k) dof_k s_k^2 / sum_k w^(age_k) dof_k,
// so that it follows a noise level that changes along the run (and the model
// misfit of a non-quadratic J, which shrinks with sigma, fades) while a few
// fits with small dof do not make it jump. Repeated evaluations of one
// candidate mean measure the noise alone, without the misfit: once there are
// any, their pooled variance (weight 0.9 per search of age) is the estimate.
// On a deterministic J the residuals are misfit alone and the replicates'
// variance is 0: the estimate then says so, and the fit's standard errors
// take the replicates' sd where it is well below the residuals' (estimator.cpp).
#pragma once

#include <cmath>
#include <cstddef>

namespace libnpgpe {

// The weight in a least-squares fit of a point whose return is the mean of m
// evaluations, relative to a point evaluated once: the inverse ratio of their
// errors' variances, noise / m + misfit against noise + misfit. The noise
// averages out over repeats, the model's misfit does not; exact returns
// (noise 0) make a repeat worth no more than one evaluation.
struct RepeatWeight {
    double noise = 0.0, misfit = 0.0; // variances

    // Between 1 and m, also for variances at or beyond the double range
    // (returns near its end): there the same ratio is taken as
    // (1 + r) / (1/m + r), r = misfit / noise, and 1 where both are infinite.
    double of(std::size_t m) const noexcept
    {
        if (m <= 1 || !(noise > 0.0))
            return 1.0;
        const double n = static_cast<double>(m), w = (noise + misfit) / (noise / n + misfit);
        if (std::isfinite(w))
            return w;
        const double r = misfit / noise;
        return std::isfinite(r) ? (1.0 + r) / (1.0 / n + r) : 1.0;
    }
};

class NoiseEstimate {
public:
    static constexpr double forget = 0.5, forget_replicates = 0.9;

    // One fit's residual sd and its degrees of freedom (0: nothing learnt).
    void observe_residuals(double sd, std::size_t dof) noexcept { fits_.add(forget, sd, dof); }
    // The sum of squared deviations of m repeated returns of one point.
    void observe_replicates(double sum_sq, std::size_t m) noexcept
    {
        if (m >= 2)
            replicates_.add(forget_replicates, std::sqrt(sum_sq / static_cast<double>(m - 1)), m - 1);
    }
    bool known() const noexcept { return fits_.dof > 0.0 || replicates_.dof > 0.0; }
    // Whether repeated evaluations measured the noise apart from the misfit.
    bool replicated() const noexcept { return replicates_.dof > 0.0; }
    double sd() const noexcept { return replicates_.dof > 0.0 ? replicates_.sd() : fits_.sd(); }
    // Whether repeated evaluations showed the returns exact (sd 0).
    bool exact() const noexcept { return replicated() && sd() == 0.0; }
    // Repeats weighed by the replicates' variance and the misfit, the
    // residuals' variance beyond it; without replicates every point weighs 1.
    RepeatWeight repeat_weight() const noexcept
    {
        if (!replicated())
            return {};
        const double noise = replicates_.sd() * replicates_.sd(), residual = fits_.sd() * fits_.sd();
        return {noise, residual > noise ? residual - noise : 0.0};
    }

    template <class Io>
    void fields(Io &io)
    {
        fits_.fields(io, "sum", "dof");
        replicates_.fields(io, "rep_sum", "rep_dof");
    }
    const char *check() const noexcept
    {
        return fits_.valid() && replicates_.valid() ? nullptr : "noise estimate out of range";
    }

private:
    // A pooled variance: sum = sum_k w^(age_k) n_k sd_k^2 over dof = sum_k w^(age_k) n_k.
    struct Pool {
        double sum = 0.0, dof = 0.0;
        void add(double w, double sd, std::size_t n) noexcept
        {
            if (n == 0 || !std::isfinite(sd))
                return;
            sum = w * sum + static_cast<double>(n) * sd * sd;
            dof = w * dof + static_cast<double>(n);
        }
        double sd() const noexcept { return dof > 0.0 ? std::sqrt(sum / dof) : 0.0; }
        bool valid() const noexcept { return sum >= 0.0 && dof >= 0.0 && std::isfinite(dof); }
        template <class Io>
        void fields(Io &io, const char *sum_name, const char *dof_name)
        {
            io.f64(sum_name, sum);
            io.f64(dof_name, dof);
        }
    };
    Pool fits_;       // residuals of the regression fits
    Pool replicates_; // repeated candidate evaluations
};

} // namespace libnpgpe
