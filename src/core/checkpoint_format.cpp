// The checkpoint format as a document: the field lists run on the Describe
// end (core/checkpoint_io.hpp) over a reference engine with every optional
// part present, and the extents the lists name ("dim", "dh*dh") are checked
// against the sizes of that engine and of a PGPE one, so the document cannot
// drift from the code.
#include <iterator>

#include "core/checkpoint.hpp"
#include "core/checkpoint_describe.hpp"

namespace libnpgpe {

using checkpoint_io::Describe;

std::string Checkpoint::describe(std::uint32_t version, Error &err)
{
    // Newton PGPE with every optional part: the regression estimator, a ring
    // holding a sample, bounds, pending samples and a free list out of order.
    // A PGPE engine, with its empty Hessian, checks the extents only.
    const double mu[3] = {0.5, -0.5, 0.25}, sigma[3] = {1.0, 0.5, 2.0}, lo[3] = {-5, -5, -5}, hi[3] = {5, 5, 5};
    Engine newton(NPGPE_NEWTON, 2, mu, sigma, 8, 1), pgpe(NPGPE_PGPE, 3, mu, sigma, 4, 1);
    Error inner;
    if (newton.set_option(NPGPE_OPTION_ESTIMATOR, NPGPE_ESTIMATOR_REGRESSION, inner) ||
        newton.set_option(NPGPE_OPTION_SAMPLE_REUSE, 8, inner) ||
        newton.set_bounds(lo, hi, inner) || pgpe.set_bounds(lo, hi, inner)) {
        err.fail(NPGPE_EINTERNAL, "reference engine: %s", inner.text());
        return "";
    }
    for (Engine *e : {&newton, &pgpe}) {
        double theta[3];
        std::uint64_t ids[3];
        for (std::uint64_t &id : ids)
            if (e->sample(theta, &id, inner)) {
                err.fail(NPGPE_EINTERNAL, "reference engine: %s", inner.text());
                return "";
            }
        e->tell(ids[0], 1.0, inner);
    }

    std::string listing;
    for (Engine *e : {&newton, &pgpe}) {
        const std::uint64_t d = e->dim(), dh = e->options().method == NPGPE_NEWTON ? d : 0;
        const std::uint64_t p = RegressionEstimator::coefficients(d);
        const Describe::Symbol symbols[] = {{"dim", d}, {"dh", dh}, {"p", p}, {"gram", p * (p + 1) / 2}};
        Describe io(version, symbols, std::size(symbols), e == &newton ? &listing : nullptr);
        Shape shape = shape_of(*e);
        shape_fields(io, shape);
        e->fields(io);
        if (!io.ok()) {
            err.fail(NPGPE_EINTERNAL, "the field lists and their description disagree: %s", io.error().c_str());
            return "";
        }
    }
    return listing;
}

} // namespace libnpgpe
