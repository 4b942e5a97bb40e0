// The handle's own random generator: MT19937 as a gsl_rng_type of
// libnpgpe's (GSL's documented extension point), drawing bit for bit what
// gsl_rng_mt19937 draws from the same seed, with GSL's ziggurat Gaussian
// sampler on top, so the same seed draws the same numbers on every platform.
// Its state is libnpgpe's own struct, reached through gsl_rng_state(), so a
// checkpoint stores it without knowing anything private to GSL.
#pragma once

#include <cstdint>

#include <gsl/gsl_rng.h>

namespace libnpgpe {

class Generator {
public:
    static constexpr int words = 624; // of MT19937's state, 32 bits each

    // The state behind gsl_rng_state(raw()): the words and the position of
    // the next one to temper (words: regenerate first).
    struct State {
        std::uint32_t mt[words];
        std::uint32_t mti;
    };
    // The gsl_rng_type of this generator, for a gsl_rng of one's own.
    static const gsl_rng_type *type() noexcept;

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

    // The words, then the position (checkpoint_io.hpp).
    template <class Io>
    void fields(Io &io)
    {
        State &st = state();
        io.u32s("mt", st.mt, words);
        io.u32("mti", st.mti);
    }
    // Nullptr, or what makes a loaded state one the generator cannot be in.
    const char *check() const noexcept;

private:
    State &state() noexcept { return *static_cast<State *>(gsl_rng_state(rng_)); }
    const State &state() const noexcept { return *static_cast<const State *>(gsl_rng_state(rng_)); }

    gsl_rng *rng_;
};

} // namespace libnpgpe
