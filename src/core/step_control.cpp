#include "core/step_control.hpp"

namespace libnpgpe {

namespace {

class UnitStep final : public StepControl {
public:
    bool searches() const noexcept override { return false; }
    std::size_t candidates(const LineSearch &) const noexcept override { return 0; }
    double candidate_t(const LineSearch &, double, std::size_t) const noexcept override { return 1.0; }
    double predict(SearchState &, double, double) const noexcept override { return 0.0; }
    void begin(SearchState &, double, bool) const noexcept override {}
    SearchOutcome observe(const SearchState &, const double *, bool, std::size_t) const noexcept override
    {
        SearchOutcome o;
        o.done = true;
        o.t = 1.0;
        return o;
    }
    void commit(SearchState &, const SearchOutcome &) const noexcept override {}
};

class LineSearchControl final : public StepControl {
public:
    bool searches() const noexcept override { return true; }
    std::size_t candidates(const LineSearch &ls) const noexcept override { return ls.candidates(); }
    double candidate_t(const LineSearch &ls, double, std::size_t k) const noexcept override
    {
        return ls.candidate(k);
    }
    double predict(SearchState &, double slope, double) const noexcept override { return 0.5 * slope; }
    void begin(SearchState &s, double slope, bool repeated) const noexcept override
    {
        // Under noise the value kept from the last search is biased upwards
        // (it won a comparison): measure f(0) again.
        s.line_search.start(slope, s.f0_known && !repeated, s.f0);
    }
    SearchOutcome observe(const SearchState &s, const double *means, bool exact,
                          std::size_t shortenings) const noexcept override
    {
        SearchOutcome o;
        o.line_search = s.line_search;
        o.done = o.line_search.observe(means, exact, shortenings);
        o.t = o.done ? o.line_search.accepted_t() : 0.0;
        return o;
    }
    void commit(SearchState &s, const SearchOutcome &o) const noexcept override
    {
        s.line_search = o.line_search;
        if (o.done) {
            s.f0_known = true;
            s.f0 = o.line_search.accepted_value();
        }
    }
};

class TrustRegionControl final : public StepControl {
public:
    bool searches() const noexcept override { return true; }
    std::size_t candidates(const LineSearch &) const noexcept override { return 2; }
    // The mean, then the step.
    double candidate_t(const LineSearch &, double tried_fraction, std::size_t k) const noexcept override
    {
        return k == 0 ? 0.0 : tried_fraction;
    }
    double predict(SearchState &s, double slope, double length) const noexcept override
    {
        s.tried_fraction = s.trust_region.start(length);
        // With H' direction = -g: g^T s + 1/2 s^T H' s = slope t (1 - t/2) for s = t direction.
        s.predicted = slope * s.tried_fraction * (1.0 - 0.5 * s.tried_fraction);
        return s.predicted;
    }
    void begin(SearchState &, double, bool) const noexcept override {}
    SearchOutcome observe(const SearchState &s, const double *means, bool, std::size_t) const noexcept override
    {
        SearchOutcome o;
        o.trust_region = s.trust_region;
        o.t = o.trust_region.observe(s.predicted, means[0], means[1]);
        o.done = true;
        return o;
    }
    void commit(SearchState &s, const SearchOutcome &o) const noexcept override { s.trust_region = o.trust_region; }
};

const UnitStep unit_step;
const LineSearchControl line_search_control;
const TrustRegionControl trust_region_control;

} // namespace

const StepControl &step_control(npgpe_step_control c) noexcept
{
    switch (c) {
    case NPGPE_STEP_LINE_SEARCH: return line_search_control;
    case NPGPE_STEP_TRUST_REGION: return trust_region_control;
    case NPGPE_STEP_UNIT: break;
    }
    return unit_step;
}

} // namespace libnpgpe
