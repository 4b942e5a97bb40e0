// The whole ask/tell/step loop for hosts that evaluate the objective in one
// callback (npgpe_optimize): asks, evaluates, tells and steps until a stop
// criterion holds, retrying first any sample still pending and untold.
#pragma once

#include "core/engine.hpp"
#include "core/error.hpp"

namespace libnpgpe {

using Objective = npgpe_objective;

// NPGPE_OK with *reason the criterion that ended the run; otherwise the
// failing call's status and message, *reason NPGPE_STOP_NONE, and the engine
// as that call left it (a non-finite return leaves its sample pending).
// Allocates dim doubles once; throws std::bad_alloc.
npgpe_status optimize(Engine &e, Objective f, void *user, npgpe_stop_reason *reason, Error &err);

} // namespace libnpgpe
