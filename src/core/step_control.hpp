// How far Newton PGPE moves along its direction (npgpe_step_control), one
// strategy per value: the unit step, Armijo line search, trust region. A
// searching strategy turns the end of a batch into phases that evaluate
// candidate means mu + t direction, and reads their mean returns.
//
// The strategies keep no state of their own: what a search carries between
// phases lives in a SearchState, whose fields the engine owns (its
// checkpoint stores them) and lends for each call.
#pragma once

#include <cstddef>

#include "npgpe.h"
#include "core/line_search.hpp"
#include "core/trust_region.hpp"

namespace libnpgpe {

struct SearchState {
    LineSearch &line_search;
    TrustRegion &trust_region;
    double &tried_fraction; // of the direction, by the trust region
    double &predicted;      // the model's increase for the tried step
    bool &f0_known;         // the value at the mean, kept from the last search
    double &f0;
};

// What a phase of candidates decided, before the engine moves the mean.
struct SearchOutcome {
    bool done = false; // false: another phase of candidates follows
    double t = 0.0;    // the step length accepted, once done
    LineSearch line_search;
    TrustRegion trust_region;
};

class StepControl {
public:
    virtual ~StepControl() = default;
    // Whether a direction starts a search; if not, the engine takes the unit step.
    virtual bool searches() const noexcept = 0;
    // Candidate means a phase evaluates, and the step length of the k-th.
    virtual std::size_t candidates(const LineSearch &ls) const noexcept = 0;
    virtual double candidate_t(const LineSearch &ls, double tried_fraction, std::size_t k) const noexcept = 0;
    // The increase the quadratic model predicts for the step the first
    // phase tries, from the slope g^T direction and |direction ./ sigma|:
    // it sets the evaluations per candidate before begin().
    virtual double predict(SearchState &s, double slope, double length) const noexcept = 0;
    // Starts the search; `repeated`: candidates are evaluated more than once.
    virtual void begin(SearchState &s, double slope, bool repeated) const noexcept = 0;
    // Reads the mean returns of the phase's candidates, changing nothing:
    // commit() applies the outcome once the engine has moved the mean.
    virtual SearchOutcome observe(const SearchState &s, const double *means) const noexcept = 0;
    virtual void commit(SearchState &s, const SearchOutcome &o) const noexcept = 0;
};

// The strategy of a step-control value (never null).
const StepControl &step_control(npgpe_step_control c) noexcept;

} // namespace libnpgpe
