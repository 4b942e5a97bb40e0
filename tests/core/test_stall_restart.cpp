// The stages of a restarted search (StallRestart), against a sequence of
// iterations worked out by hand: after the restart at sigma0, a stage ends
// at the first rejected search with 20 iterations completed since it began
// and 20 without a new best; once a stage has found a new best, each that
// ends begins the next at 4 times its sigma (1, 4, 16, 64, then 100 sigma0,
// the bound); until then one that found none halves sigma (down to 1e-3
// sigma0). Neither happens before the restart, nor in a handle loaded from
// a blob without the stages. After the restart the mean moves to a better
// best sample.
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "core/stall_restart.hpp"

// cmocka's macros must come after the C++ headers.
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
#include "../test_main.h"

using libnpgpe::StallRestart;

namespace {

constexpr double abs_lo = 1e-50, abs_hi = 1e50;
const Eigen::Vector2d sigma0(0.1, 0.3);

// Completes `n` iterations of the stage under way with the best return
// `best`, `stale` of them (counting those before) without a new one; true if
// the last of them ended the stage, none before it having done so.
bool run(StallRestart &r, std::size_t n, std::size_t stale, double best, Eigen::VectorXd &sigma)
{
    for (std::size_t k = 1; k <= n; ++k) {
        r.completed();
        const bool ended = r.stage_ends(stale - n + k, best, sigma0, abs_lo, abs_hi, sigma);
        if (ended)
            return k == n;
    }
    return false;
}

void test_a_stage_that_finds_nothing_halves_sigma(void **)
{
    StallRestart r;
    Eigen::VectorXd sigma = 1e-3 * sigma0;
    r.restart(-5.0, sigma0, sigma);
    assert_true(r.restarted && sigma == Eigen::VectorXd(sigma0));
    assert_true(run(r, 20, 25, -5.0, sigma)); // ends at its 20th iteration, not before
    assert_true(sigma == Eigen::VectorXd(0.5 * sigma0));
    assert_true(r.level == 1.0);
    assert_true(run(r, 20, 45, -5.0, sigma));
    assert_true(sigma == Eigen::VectorXd(0.25 * sigma0));
    // Down to the lower bound, 1e-3 sigma0, no further.
    for (int k = 0; k < 12; ++k)
        assert_true(run(r, 20, 100, -5.0, sigma));
    assert_true(sigma == Eigen::VectorXd(1e-3 * sigma0));
}

void test_a_stage_that_finds_a_new_best_widens_the_next(void **)
{
    StallRestart r;
    Eigen::VectorXd sigma = 1e-3 * sigma0;
    r.restart(-5.0, sigma0, sigma);
    double best = -5.0;
    const double levels[] = {4.0, 16.0, 64.0, 100.0, 100.0};
    for (double level : levels) {
        best += 1.0; // found within the stage; then 20 iterations without another
        assert_true(!run(r, 19, 19, best, sigma)); // stale 19: goes on
        assert_true(run(r, 1, 20, best, sigma));   // ends at the 20th without a new best
        assert_true(r.level == level);
        for (int i = 0; i < 2; ++i)
            assert_true(sigma[i] == level * sigma0[i]);
    }
    // Once one has found a new best, a stage that finds none widens too
    // (here at the bound already), and does not halve.
    sigma = sigma0;
    assert_true(run(r, 20, 40, best, sigma));
    assert_true(r.level == 100.0 && sigma == Eigen::VectorXd(100.0 * sigma0));
    StallRestart once;
    once.restart(-5.0, sigma0, sigma);
    assert_true(run(once, 20, 20, -4.0, sigma)); // found one: 4 sigma0
    assert_true(run(once, 20, 40, -4.0, sigma)); // found none: 16 sigma0
    assert_true(once.level == 16.0 && sigma == Eigen::VectorXd(16.0 * sigma0));
    // Widened within the absolute upper bound, never below sigma0:
    // max(sigma0_i, min(4 sigma0_i, 0.2)).
    StallRestart c;
    c.restart(-5.0, sigma0, sigma);
    for (int k = 0; k < 20; ++k)
        c.completed();
    assert_true(c.stage_ends(20, -4.0, sigma0, abs_lo, 0.2, sigma));
    assert_true(sigma[0] == 0.2 && sigma[1] == 0.3);
}

void test_a_stage_needs_its_iterations_and_as_many_without_a_new_best(void **)
{
    StallRestart r;
    Eigen::VectorXd sigma = sigma0;
    r.restart(-5.0, sigma0, sigma);
    for (int k = 0; k < 19; ++k)
        r.completed();
    assert_true(!r.stage_ends(1000, -5.0, sigma0, abs_lo, abs_hi, sigma)); // 19 completed
    r.completed();
    assert_true(!r.stage_ends(19, -4.0, sigma0, abs_lo, abs_hi, sigma)); // 19 without a new best
    assert_true(sigma == Eigen::VectorXd(sigma0));
    assert_true(r.stage_ends(20, -4.0, sigma0, abs_lo, abs_hi, sigma));
}

void test_no_stage_before_the_restart_or_without_stages(void **)
{
    StallRestart before;
    Eigen::VectorXd sigma = sigma0;
    for (int k = 0; k < 100; ++k)
        before.completed();
    assert_true(!before.stage_ends(100, 1.0, sigma0, abs_lo, abs_hi, sigma));
    StallRestart older; // loaded from a blob of version 10 or before
    older.stages = false;
    older.restart(-5.0, sigma0, sigma);
    for (int k = 0; k < 100; ++k)
        older.completed();
    assert_true(!older.stage_ends(100, 1.0, sigma0, abs_lo, abs_hi, sigma));
    assert_true(sigma == Eigen::VectorXd(sigma0));
}

// The mean moves to the best sample only after the restart, with the
// mean's return known and strictly below the best told, and not in a handle
// loaded from a blob of version 11 or before.
void test_the_mean_moves_to_a_better_best_sample_only_after_the_restart(void **)
{
    StallRestart r;
    Eigen::VectorXd sigma = sigma0;
    assert_true(!r.moves_to_best(-1.0, true, -2.0)); // before the restart
    r.restart(-2.0, sigma0, sigma);
    assert_true(r.moves_to_best(-1.0, true, -2.0));
    assert_true(!r.moves_to_best(-2.0, true, -2.0)); // the mean's return is the best
    assert_true(!r.moves_to_best(-1.0, false, -2.0)); // the mean's return unknown
    StallRestart older; // loaded from a blob of version 11 or before
    older.to_best = false;
    older.restart(-2.0, sigma0, sigma);
    assert_true(!older.moves_to_best(-1.0, true, -2.0));
}

void test_the_check_refuses_a_stage_the_engine_cannot_be_in(void **)
{
    StallRestart r;
    assert_null(r.check());
    r.level = 100.0;
    assert_null(r.check());
    r.level = 0.5;
    assert_non_null(r.check());
    r.level = 101.0;
    assert_non_null(r.check());
    r.level = 4.0;
    r.best = std::numeric_limits<double>::quiet_NaN();
    assert_non_null(r.check());
}

} // namespace

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_a_stage_that_finds_nothing_halves_sigma),
    cmocka_unit_test(test_a_stage_that_finds_a_new_best_widens_the_next),
    cmocka_unit_test(test_a_stage_needs_its_iterations_and_as_many_without_a_new_best),
    cmocka_unit_test(test_no_stage_before_the_restart_or_without_stages),
    cmocka_unit_test(test_the_mean_moves_to_a_better_best_sample_only_after_the_restart),
    cmocka_unit_test(test_the_check_refuses_a_stage_the_engine_cannot_be_in),
)
