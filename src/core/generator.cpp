#include "core/generator.hpp"

#include <cstdlib>
#include <new>

#include <gsl/gsl_randist.h>

namespace libnpgpe {

namespace {

// gsl_rng_alloc reports a failed malloc through gsl_error, whose default
// handler aborts the process; build the same object by hand so that an
// allocation failure is a std::bad_alloc instead. gsl_rng_free releases it.
gsl_rng *allocate_mt19937()
{
    gsl_rng *r = static_cast<gsl_rng *>(std::malloc(sizeof(gsl_rng)));
    if (!r)
        throw std::bad_alloc();
    r->type = gsl_rng_mt19937;
    r->state = std::calloc(1, gsl_rng_mt19937->size);
    if (!r->state) {
        std::free(r);
        throw std::bad_alloc();
    }
    return r;
}

} // namespace

Generator::Generator(uint64_t seed) : rng_(allocate_mt19937()) { gsl_rng_set(rng_, fold(seed)); }

Generator::~Generator() { gsl_rng_free(rng_); }

double Generator::standard_normal() noexcept { return gsl_ran_gaussian_ziggurat(rng_, 1.0); }

} // namespace libnpgpe
