// The handle's own random generator: GSL's mt19937 with its ziggurat Gaussian
// sampler, so the same seed draws the same numbers on every platform.
#pragma once

#include <cstdint>

#include <gsl/gsl_rng.h>

namespace libnpgpe {

class Generator {
public:
    explicit Generator(uint64_t seed); // throws std::bad_alloc
    ~Generator();
    Generator(const Generator &) = delete;
    Generator &operator=(const Generator &) = delete;

    double standard_normal() noexcept;
    gsl_rng *raw() noexcept { return rng_; }
    const gsl_rng *raw() const noexcept { return rng_; }

    // mt19937 takes a 32-bit seed: the 64-bit seed is folded to high ^ low.
    static unsigned long fold(uint64_t seed) noexcept
    {
        return static_cast<unsigned long>((seed ^ (seed >> 32)) & 0xffffffffu);
    }

private:
    gsl_rng *rng_;
};

} // namespace libnpgpe
