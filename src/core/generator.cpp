#include "core/generator.hpp"

#include <new>

#include <gsl/gsl_randist.h>

namespace libnpgpe {

Generator::Generator(uint64_t seed) : rng_(gsl_rng_alloc(gsl_rng_mt19937))
{
    if (!rng_)
        throw std::bad_alloc();
    gsl_rng_set(rng_, fold(seed));
}

Generator::~Generator() { gsl_rng_free(rng_); }

double Generator::standard_normal() noexcept { return gsl_ran_gaussian_ziggurat(rng_, 1.0); }

} // namespace libnpgpe
