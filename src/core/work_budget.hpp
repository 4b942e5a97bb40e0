// A budget of work for one call, in multiply-adds, for the computations a
// step may divide over several calls (NPGPE_OPTION_STEP_WORK): each piece of
// work spends its cost, and a divided computation stops at the first piece
// boundary after the budget is spent. A call therefore does at most its
// budget plus one piece, and at least one piece.
#pragma once

#include <limits>

namespace libnpgpe {

// Where a divided computation stands after a call.
enum class Progress { running, done, failed };

struct WorkBudget {
    double left = std::numeric_limits<double>::infinity(); // +infinity: no limit

    static WorkBudget unlimited() noexcept { return WorkBudget{}; }
    static WorkBudget of(double madds) noexcept
    {
        WorkBudget b;
        b.left = madds > 0.0 ? madds : b.left;
        return b;
    }
    bool spent() const noexcept { return !(left > 0.0); }
    void spend(double madds) noexcept { left -= madds; }
};

} // namespace libnpgpe
