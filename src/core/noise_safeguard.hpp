// The statistical rules of the noise-aware Newton step (npgpe_set_safeguard,
// NPGPE_SAFEGUARD_NOISE): how many standard errors an estimate must clear to
// be trusted, whether a gradient estimate carries any information, and the
// radius, in units of sigma, beyond which the local model of the samples is
// not followed.
//
// References: Nocedal & Wright, Numerical Optimization (2006), ch. 3.4
// (modified Newton) and ch. 4 (trust regions); Byrd, Chin, Nocedal & Wu,
// Sample size selection in optimization methods for machine learning, Math.
// Program. 134 (2012) (a gradient is used once its norm clears its sampling
// error); Levenberg-Marquardt damping, here by the estimate's own noise;
// Sidak's correction for several simultaneous confidence bands.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace libnpgpe {

struct NoiseSafeguard {
    // Probability with which all curvatures of a step lie within the bands
    // their floors come from.
    static constexpr double confidence = 0.95;
    // Steps are cut to this many sigma per sqrt(dim): |Delta ./ sigma| <= radius * sqrt(d).
    static constexpr double radius = 20.0;

    // How many standard errors a curvature estimated from n >= 2 samples must
    // clear in dimension dim: the two-sided quantile of Student's t with
    // n - 1 degrees of freedom at the Sidak level 1 - confidence^(1/dim) (a
    // standard error from few samples is itself uncertain, and dim curvatures
    // are tested at once): 1.98 for one curvature from 100 samples, 2.64 for
    // six, 12.7 from two.
    static double multiple(std::size_t n, std::size_t dim) noexcept;

    // multiple(n, dim), remembered for the last (n, dim): batches keep their
    // size, and the quantile costs as much as a whole small step.
    class Multiple {
    public:
        double operator()(std::size_t n, std::size_t dim) noexcept
        {
            if (n != n_ || dim != dim_) {
                value_ = multiple(n, dim);
                n_ = n;
                dim_ = dim;
            }
            return value_;
        }

    private:
        std::size_t n_ = 0, dim_ = 0;
        double value_ = 0.0;
    };

    // Whether g clears its noise: sum (g_i / se_i)^2 > dim, the expected
    // value of that sum if the true gradient were zero. An entry with se_i = 0
    // counts as informative when g_i != 0. se must be finite.
    static bool informative(const Eigen::VectorXd &g, const Eigen::VectorXd &se) noexcept;

    // The factor in (0, 1] that brings |delta ./ sigma| within radius * sqrt(d).
    static double fraction(const Eigen::VectorXd &delta, const Eigen::VectorXd &sigma) noexcept;
};

} // namespace libnpgpe
