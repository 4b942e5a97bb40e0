// libnpgpe's MT19937 gsl_rng_type against GSL's own gsl_rng_mt19937, an
// independent implementation of the same generator: the same words, uniforms
// and ziggurat Gaussians for a million draws from each of several seeds
// (seed 0 included, which both read as 4357). Checkpoints of format versions
// 1 and 2 were written with GSL's generator; they continue bit-identically
// only if the two agree.
#include <cstdint>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "core/generator.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using libnpgpe::Generator;

namespace {

const unsigned long seeds[] = {0, 1, 4357, 5489, 20240917, 0x7fffffff, 0xffffffff};

gsl_rng *ours()
{
    gsl_rng *r = gsl_rng_alloc(Generator::type());
    assert_non_null(r);
    return r;
}

// Mismatches between a million draws of ours and of GSL's from each seed.
template <class Draws>
long mismatches_over_the_seeds(Draws differ)
{
    long mismatches = 0;
    for (unsigned long seed : seeds) {
        gsl_rng *a = ours(), *b = gsl_rng_alloc(gsl_rng_mt19937);
        gsl_rng_set(a, seed);
        gsl_rng_set(b, seed);
        for (long i = 0; i < 1000000; ++i)
            mismatches += differ(a, b);
        gsl_rng_free(a);
        gsl_rng_free(b);
    }
    return mismatches;
}

void test_words_match_gsl_mt19937_for_a_million_draws(void **)
{
    assert_int_equal(mismatches_over_the_seeds([](gsl_rng *a, gsl_rng *b) { return gsl_rng_get(a) != gsl_rng_get(b); }), 0);
}

void test_uniforms_and_gaussians_match_gsl_mt19937(void **)
{
    assert_int_equal(mismatches_over_the_seeds([](gsl_rng *a, gsl_rng *b) {
                         return (gsl_rng_uniform(a) != gsl_rng_uniform(b)) +
                                (gsl_ran_gaussian_ziggurat(a, 1.0) != gsl_ran_gaussian_ziggurat(b, 1.0));
                     }),
                     0);
}

// The handle's generator folds its 64-bit seed and draws standard normals.
void test_the_handle_generator_draws_what_gsl_draws_from_the_folded_seed(void **)
{
    const std::uint64_t seeds64[] = {0, 42, 0x123456789abcdefull, ~0ull};
    for (std::uint64_t seed : seeds64) {
        Generator g(seed);
        gsl_rng *b = gsl_rng_alloc(gsl_rng_mt19937);
        gsl_rng_set(b, static_cast<unsigned long>((seed ^ (seed >> 32)) & 0xffffffffu));
        long mismatches = 0;
        for (long i = 0; i < 1000000; ++i)
            mismatches += g.standard_normal() != gsl_ran_gaussian_ziggurat(b, 1.0);
        assert_int_equal(mismatches, 0);
        gsl_rng_free(b);
    }
}

// The state is libnpgpe's struct, reached through GSL's public calls.
void test_the_state_is_reached_through_gsl_rng_state(void **)
{
    gsl_rng *a = ours();
    assert_int_equal(gsl_rng_size(a), sizeof(Generator::State));
    assert_int_equal(gsl_rng_max(a), 0xffffffffUL);
    assert_int_equal(gsl_rng_min(a), 0);
    gsl_rng_set(a, 5489);
    const Generator::State *st = static_cast<const Generator::State *>(gsl_rng_state(a));
    // Matsumoto and Nishimura's published first word of the state from seed 5489.
    assert_int_equal(st->mt[0], 5489u);
    assert_int_equal(st->mti, 624u);
    // ... and the first output of mt19937ar.c's init_genrand(5489).
    assert_int_equal(gsl_rng_get(a), 3499211612UL);
    gsl_rng_free(a);
}

} // namespace

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_words_match_gsl_mt19937_for_a_million_draws),
    cmocka_unit_test(test_uniforms_and_gaussians_match_gsl_mt19937),
    cmocka_unit_test(test_the_handle_generator_draws_what_gsl_draws_from_the_folded_seed),
    cmocka_unit_test(test_the_state_is_reached_through_gsl_rng_state),
)
