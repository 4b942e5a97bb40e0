#include "core/generator.hpp"

#include <cstdlib>
#include <new>

#include <gsl/gsl_randist.h>

namespace libnpgpe {

namespace {

using State = Generator::State;
constexpr int n = Generator::words, m = 397;
constexpr std::uint32_t upper = 0x80000000u, lower = 0x7fffffffu;

// Matsumoto and Nishimura's MT19937 with GSL's seeding (gsl/rng/mt.c, the
// 2002 initialization; seed 0 means 4357), so that gsl_rng_mt19937 is an
// independent implementation to test it against.
void mt_set(void *vstate, unsigned long s)
{
    State &st = *static_cast<State *>(vstate);
    if (s == 0)
        s = 4357;
    st.mt[0] = static_cast<std::uint32_t>(s & 0xffffffffu);
    for (int i = 1; i < n; ++i)
        st.mt[i] = 1812433253u * (st.mt[i - 1] ^ (st.mt[i - 1] >> 30)) + static_cast<std::uint32_t>(i);
    st.mti = n;
}

inline std::uint32_t twist(std::uint32_t a, std::uint32_t b, std::uint32_t far) noexcept
{
    const std::uint32_t y = (a & upper) | (b & lower);
    return far ^ (y >> 1) ^ ((y & 1u) ? 0x9908b0dfu : 0u);
}

unsigned long mt_get(void *vstate)
{
    State &st = *static_cast<State *>(vstate);
    std::uint32_t *mt = st.mt;
    if (st.mti >= static_cast<std::uint32_t>(n)) {
        int k = 0;
        for (; k < n - m; ++k)
            mt[k] = twist(mt[k], mt[k + 1], mt[k + m]);
        for (; k < n - 1; ++k)
            mt[k] = twist(mt[k], mt[k + 1], mt[k + (m - n)]);
        mt[n - 1] = twist(mt[n - 1], mt[0], mt[m - 1]);
        st.mti = 0;
    }
    std::uint32_t y = mt[st.mti++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680u;
    y ^= (y << 15) & 0xefc60000u;
    y ^= y >> 18;
    return y;
}

double mt_get_double(void *vstate) { return static_cast<double>(mt_get(vstate)) / 4294967296.0; }

const gsl_rng_type mt19937_type = {"libnpgpe-mt19937", 0xffffffffUL, 0, sizeof(State), &mt_set, &mt_get,
                                   &mt_get_double};

// gsl_rng_alloc reports a failed malloc through gsl_error, whose default
// handler aborts the process; build the same object by hand so that an
// allocation failure is a std::bad_alloc instead. gsl_rng_free releases it.
gsl_rng *allocate()
{
    gsl_rng *r = static_cast<gsl_rng *>(std::malloc(sizeof(gsl_rng)));
    if (!r)
        throw std::bad_alloc();
    r->type = &mt19937_type;
    r->state = std::calloc(1, sizeof(State));
    if (!r->state) {
        std::free(r);
        throw std::bad_alloc();
    }
    return r;
}

} // namespace

const gsl_rng_type *Generator::type() noexcept { return &mt19937_type; }

Generator::Generator(uint64_t seed) : rng_(allocate()) { gsl_rng_set(rng_, fold(seed)); }

Generator::~Generator() { gsl_rng_free(rng_); }

double Generator::standard_normal() noexcept { return gsl_ran_gaussian_ziggurat(rng_, 1.0); }

const char *Generator::check() const noexcept
{
    const State &st = state();
    if (st.mti > static_cast<std::uint32_t>(n))
        return "generator position beyond its 624 words";
    // Only the top bit of the first word enters the recurrence: with it and
    // every other word zero, MT19937 yields zeros forever.
    bool zero = (st.mt[0] & upper) == 0;
    for (int i = 1; i < n && zero; ++i)
        zero = st.mt[i] == 0;
    return zero ? "degenerate generator state" : nullptr;
}

} // namespace libnpgpe
