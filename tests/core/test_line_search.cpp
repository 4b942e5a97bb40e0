// The step-length search along a direction, on one-dimensional profiles
// whose maximizer is known in closed form: the parabola f(t) = f0 + s t -
// c t^2 / 2, whose peak is s / c. Once the returns are known exact, a
// failed step is shortened to the parabola's peak through f(0), the slope
// and f(t) (exactly the true peak when the profile is that parabola), kept
// within [t/10, t/2] and never below min_t; otherwise it halves. Expansion
// and the rejection of a step that does not improve are as before; a caller
// may end the search for exact returns after a number of shortened steps.
#include <cmath>
#include <vector>

#include "core/line_search.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using libnpgpe::LineSearch;

namespace {

struct Parabola {
    double f0, s, c;
    double operator()(double t) const { return f0 + s * t - 0.5 * c * t * t; }
};

// Runs a search with f(0) known and the model's slope (the profile's own
// unless given); returns the candidates it asked, in order.
std::vector<double> search(const Parabola &f, bool exact, LineSearch &ls, double slope = NAN,
                           std::size_t shortenings = 0)
{
    ls.start(std::isnan(slope) ? f.s : slope, true, f.f0);
    std::vector<double> asked;
    for (int phase = 0; phase < 40; ++phase) {
        assert_int_equal(ls.candidates(), 1);
        const double t = ls.candidate(0), v = f(t);
        asked.push_back(t);
        if (ls.observe(&v, exact, shortenings))
            return asked;
    }
    fail_msg("the search did not end in 40 phases");
    return asked;
}

// The Newton step overshoots by a factor 1 / 0.3: the peak of the true
// parabola is 0.3, and the parabola through f(0), the slope and f(1) is the
// true one, so the second candidate is the peak itself (to rounding), which
// satisfies the condition and ends the search.
void test_exact_values_step_to_the_parabolas_peak(void **)
{
    const Parabola f{2.0, 1.5, 5.0};
    LineSearch ls;
    const std::vector<double> asked = search(f, true, ls);
    assert_int_equal(asked.size(), 2);
    assert_true(asked[0] == 1.0);
    assert_true(std::fabs(asked[1] - f.s / f.c) <= 1e-15);
    assert_true(std::fabs(ls.accepted_t() - 0.3) <= 1e-15);
    assert_true(ls.accepted_value() == f(asked[1]));
}

// Values not known exact: halving. f(1) = 1 < f0 fails; f(1/2) =
// 2.125 satisfies the condition, so the search accepts 1/2, farther from the
// peak 0.3 than the interpolating search's step.
void test_values_not_known_exact_halve(void **)
{
    const Parabola f{2.0, 1.5, 5.0};
    LineSearch ls;
    const std::vector<double> asked = search(f, false, ls);
    assert_int_equal(asked.size(), 2);
    assert_true(asked[0] == 1.0 && asked[1] == 0.5);
    assert_true(ls.accepted_t() == 0.5);
}

// The safeguards. A peak below t/10 (f(1) far below f(0)) gives t/10; from
// f(1/10) the parabola is exact again. A peak that t/10 and min_t both
// exceed gives min_t, and a step that fails there ends the search: no
// candidate is ever shorter than min_t. The parabola through a value of
// f(1) barely short of the condition peaks near 1/2, and 1/2 bounds it.
void test_the_shortened_step_stays_within_a_tenth_and_a_half(void **)
{
    const Parabola steep{0.0, 1.0, 25.0}; // peak 0.04
    LineSearch ls;
    std::vector<double> asked = search(steep, true, ls);
    assert_int_equal(asked.size(), 3);
    assert_true(asked[1] == 0.1);                        // 1/10 of 1, not the peak
    assert_true(std::fabs(asked[2] - 0.04) <= 1e-15);    // the peak, from f(0.1)
    assert_true(std::fabs(ls.accepted_t() - 0.04) <= 1e-15);

    const Parabola steeper{0.0, 1.0, 1000.0}; // peak 0.001, below min_t
    asked = search(steeper, true, ls);
    assert_int_equal(asked.size(), 3);
    assert_true(asked[1] == 0.1 && asked[2] == LineSearch::min_t);
    assert_true(ls.accepted_t() == 0.0 && ls.accepted_value() == steeper.f0);

    // c just above 2 s (1 - c1): f(1) just below f0 + c1 s.
    const double c = 2.0 * 1.0 * (1.0 - LineSearch::c1) * (1.0 + 1e-9);
    const Parabola shallow{0.0, 1.0, c};
    asked = search(shallow, true, ls);
    assert_true(asked.size() >= 2);
    assert_true(asked[1] <= 0.5 && asked[1] > 0.49);
}

// A direction along which nothing improves: every candidate lowers f. The
// search ends with t = 0 after trying min_t, each candidate shorter than the
// one before and at least a tenth of it.
void test_a_descent_direction_is_rejected(void **)
{
    const Parabola down{1.0, -1.0, 0.0}; // f decreases along the direction
    LineSearch ls;
    // The slope the search is told is the model's (positive); the returns say otherwise.
    const std::vector<double> asked = search(down, true, ls, 1.0);
    assert_true(ls.accepted_t() == 0.0 && ls.accepted_value() == down.f0);
    for (std::size_t k = 1; k < asked.size(); ++k)
        assert_true(asked[k] < asked[k - 1] && asked[k] >= 0.1 * asked[k - 1]);
    assert_true(asked.back() == LineSearch::min_t);
}

// A limit of one shortened step for exact returns: along the descending
// profile the search evaluates t = 1 and the parabola's shortened step, both
// worse than f(0), and ends rejected there instead of going on down to
// min_t. A shortened step that succeeds is still accepted (the overshooting
// parabola's peak), and values not known exact ignore the limit: halving goes
// on down to min_t.
void test_exact_values_stop_after_the_shortenings_allowed(void **)
{
    const Parabola down{1.0, -1.0, 0.0};
    LineSearch ls;
    std::vector<double> asked = search(down, true, ls, 1.0, 1);
    assert_int_equal(asked.size(), 2);
    assert_true(asked[0] == 1.0 && asked[1] == 0.25); // the parabola through f(0) = 1, slope 1, f(1) = 0
    assert_true(ls.accepted_t() == 0.0 && ls.accepted_value() == down.f0);
    assert_null(ls.check());

    const Parabola over{2.0, 1.5, 5.0}; // peak 0.3, as in the first test
    asked = search(over, true, ls, NAN, 1);
    assert_int_equal(asked.size(), 2);
    assert_true(std::fabs(ls.accepted_t() - 0.3) <= 1e-15);

    asked = search(down, false, ls, 1.0, 1);
    assert_int_equal(asked.size(), 7); // 1, 1/2, ..., 1/64
    assert_true(asked.back() == LineSearch::min_t && ls.accepted_t() == 0.0);
    assert_null(ls.check());
}

// Expansion, unchanged: a profile that still rises at t = 1 doubles the step
// while it improves. Peak at 3: candidates 1, 2, 4; f(4) < f(2), so 2.
void test_an_undershooting_step_doubles(void **)
{
    const Parabola f{0.0, 3.0, 1.0};
    for (int exact = 0; exact < 2; ++exact) {
        LineSearch ls;
        const std::vector<double> asked = search(f, exact != 0, ls);
        assert_int_equal(asked.size(), 3);
        assert_true(asked[0] == 1.0 && asked[1] == 2.0 && asked[2] == 4.0);
        assert_true(ls.accepted_t() == 2.0);
    }
}

} // namespace

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_exact_values_step_to_the_parabolas_peak),
    cmocka_unit_test(test_values_not_known_exact_halve),
    cmocka_unit_test(test_the_shortened_step_stays_within_a_tenth_and_a_half),
    cmocka_unit_test(test_a_descent_direction_is_rejected),
    cmocka_unit_test(test_exact_values_stop_after_the_shortenings_allowed),
    cmocka_unit_test(test_an_undershooting_step_doubles),
)
