// Running sums of returns kept exact and overflow-free: returns enter as
// R - R_0 (R_0 the first return since reset), and sums weighted by them are
// stored multiplied by 2^-exponent, the exponent growing whenever a return
// could otherwise overflow them. Centring leaves every estimate with an
// optimal baseline or a fitted constant unchanged, and makes identical
// returns sum to exactly zero.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstddef>

namespace libnpgpe {

class ReturnScale {
public:
    // Binary exponent the scaled sums stay below: 2^500, so that sums of
    // squared scaled returns (variance estimates) cannot overflow either.
    static constexpr int limit = 500;

    void reset() noexcept { ref_ = 0.0, exponent_ = 0; }

    // Admits `ret` as sample number n + 1 (n = samples admitted so far) with
    // `weight` the largest factor it is multiplied by in a sum (a weight below
    // 1, or NaN, counts as 1; an infinite one as the largest double). Returns
    // the power of two k >= 0 by which every R-weighted sum must be multiplied
    // by 2^-k before the scaled return is added.
    int admit(double ret, double weight, std::size_t n) noexcept
    {
        if (n == 0)
            ref_ = ret;
        // Both finite, so a comparison does what fmax would, without the libm call.
        const double size = std::fabs(ret) > std::fabs(ref_) ? std::fabs(ret) : std::fabs(ref_);
        if (size == 0.0)
            return 0;
        // Far below the bound the answer is 0 without ilogb: ilogb(size) +
        // ilogb(weight) + ilogb(n + 1) + 4 <= 199 + 199 + 63 + 4 < limit.
        if (exponent_ >= 0 && size < 0x1p200 && weight < 0x1p200)
            return 0;
        // (ilogb of 0, NaN or infinity is INT_MIN or INT_MAX.)
        const int w = weight >= 1.0 ? (weight <= DBL_MAX ? std::ilogb(weight) : DBL_MAX_EXP) : 0;
        const int bound = std::ilogb(size) + w + std::ilogb(static_cast<double>(n + 1)) + 4;
        const int excess = bound - exponent_ - limit;
        if (excess <= 0)
            return 0;
        exponent_ += excess;
        return excess;
    }

    // (R - R_0) * 2^-exponent
    double scaled(double ret) const noexcept
    {
        return exponent_ == 0 ? ret - ref_ : std::ldexp(ret, -exponent_) - std::ldexp(ref_, -exponent_);
    }
    double reference() const noexcept { return ref_; }
    int exponent() const noexcept { return exponent_; }

    // The reference and exponent (core/checkpoint_io.hpp), in either of the
    // two orders the format has them.
    enum Order { exponent_first, reference_first };
    template <class Io>
    void fields(Io &io, Order order)
    {
        if (order == exponent_first)
            io.i32("exponent", exponent_);
        io.f64("reference", ref_);
        if (order == reference_first)
            io.i32("exponent", exponent_);
    }
    // Whether this is a scale sums of n samples can have: nothing before the
    // first, and an exponent no finite return can push beyond 4096.
    bool valid(std::size_t n) const noexcept
    {
        return std::isfinite(ref_) && exponent_ >= 0 && exponent_ <= 4096 &&
               (n > 0 || (ref_ == 0.0 && exponent_ == 0));
    }

private:
    double ref_ = 0.0;
    int exponent_ = 0;
};

} // namespace libnpgpe
