// How far Newton PGPE moves along its direction (npgpe_step_control), one
// strategy per value: the unit step, Armijo line search, trust region. A
// searching strategy turns the end of a batch into phases that evaluate
// candidate means mu + t direction, and reads their mean returns.
//
// The strategies are stateless; what a search carries between phases is a
// SearchState, which the engine holds (one per engine) and passes to each
// call. It lists its own checkpoint fields.
#pragma once

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "npgpe.h"
#include "core/line_search.hpp"
#include "core/trust_region.hpp"

namespace libnpgpe {

struct SearchState {
    LineSearch line_search;
    TrustRegion trust_region;
    Eigen::VectorXd direction; // found by the last estimate
    double slope = 0.0;          // g^T direction
    double tried_fraction = 1.0; // of the direction, by the trust region
    double predicted = 0.0;      // the model's increase for the tried step
    bool f0_known = false;       // the value at the mean, kept from the last search
    double f0 = 0.0;
    double candidate_mean[2] = {0.0, 0.0}; // running means of the candidates' returns
    double candidate_m2[2] = {0.0, 0.0};   // their sums of squared deviations
    std::size_t candidate_told[2] = {0, 0}; // returns in them (not stored: Engine::recount_candidates)
    std::size_t evaluations = 0;           // per candidate in this search (0: the option's)

    explicit SearchState(Eigen::Index dim) : direction(Eigen::VectorXd::Zero(dim)) {}

    void clear_candidates() noexcept
    {
        candidate_mean[0] = candidate_mean[1] = 0.0;
        candidate_m2[0] = candidate_m2[1] = 0.0;
        candidate_told[0] = candidate_told[1] = 0;
    }
    // Welford's update of candidate k's running mean and sum of squares, in
    // whatever order the host tells the candidate's returns.
    void observe_candidate(std::size_t k, double ret) noexcept
    {
        const double n = static_cast<double>(++candidate_told[k]);
        const double before = ret - candidate_mean[k];
        candidate_mean[k] += before / n;
        candidate_m2[k] += before * (ret - candidate_mean[k]);
    }

    // Version 1's fields; versions 2 on add evaluation_fields() and
    // replicate_fields(), which the format stores apart.
    template <class Io>
    void fields(Io &io)
    {
        io.f64s("direction", direction, "dim");
        io.f64("slope", slope);
        io.f64("tried_fraction", tried_fraction);
        io.f64("predicted", predicted);
        io.flag("f0_known", f0_known);
        io.f64("f0", f0);
        io.f64("candidate_mean_0", candidate_mean[0]);
        io.f64("candidate_mean_1", candidate_mean[1]);
        io.push("line_search");
        line_search.fields(io);
        io.pop();
        io.push("trust_region");
        trust_region.fields(io);
        io.pop();
    }
    template <class Io>
    void evaluation_fields(Io &io) { io.count("evaluations", evaluations); }
    template <class Io>
    void replicate_fields(Io &io)
    {
        io.f64("candidate_m2_0", candidate_m2[0]);
        io.f64("candidate_m2_1", candidate_m2[1]);
    }

    // `searching`: a phase of candidates is under way, under the strategy
    // `control`; sigma that of the distribution. nullptr, or a reason.
    const char *check(bool searching, npgpe_step_control control, const Eigen::VectorXd &sigma) const noexcept
    {
        if (!std::isfinite(slope) || !std::isfinite(predicted) || !std::isfinite(f0) ||
            !std::isfinite(candidate_mean[0]) || !std::isfinite(candidate_mean[1]))
            return "step-length control values not finite";
        if (!(tried_fraction >= 0.0 && tried_fraction <= 1.0))
            return "trust region state out of range";
        if (const char *what = trust_region.check())
            return what;
        if (const char *what = line_search.check())
            return what;
        // Every candidate mean mu + t direction, t <= 2 max_t, and its
        // perturbation t direction ./ sigma stay finite.
        for (Eigen::Index i = 0; i < direction.size(); ++i)
            if (!(std::fabs(direction[i]) <= 1e300 && std::fabs(direction[i]) <= 1e300 * sigma[i]))
                return "search direction out of range";
        if (searching && control == NPGPE_STEP_LINE_SEARCH && line_search.candidates() < 1)
            return "a line-search phase with no candidate";
        if (!(candidate_m2[0] >= 0.0 && candidate_m2[1] >= 0.0))
            return "noise estimate out of range";
        if (!searching && (candidate_mean[0] != 0.0 || candidate_mean[1] != 0.0 ||
                           candidate_m2[0] != 0.0 || candidate_m2[1] != 0.0))
            return "candidate returns outside a step-length phase";
        return nullptr;
    }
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
    // Reads the mean returns of the phase's candidates (`exact`: repeated
    // evaluations have shown the returns exact; `shortenings`: the shortened
    // steps a line search then tries before it rejects the step, 0 for no
    // limit), changing nothing: commit() applies the outcome once the
    // engine has moved the mean.
    virtual SearchOutcome observe(const SearchState &s, const double *means, bool exact,
                                  std::size_t shortenings) const noexcept = 0;
    virtual void commit(SearchState &s, const SearchOutcome &o) const noexcept = 0;
};

// The strategy of a step-control value (never null).
const StepControl &step_control(npgpe_step_control c) noexcept;

} // namespace libnpgpe
