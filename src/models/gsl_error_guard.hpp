// GSL reports a failed allocation through its error handler, whose default
// prints and aborts. The library must return NPGPE_ENOMEM instead, so GSL
// calls that can fail are made inside a GslErrorGuard: it switches GSL's
// handler off (failures are then seen only as NULL or a status) and restores
// the host's handler, whatever it was, when it goes out of scope.
//
// GSL's handler is one process-wide pointer. The guards of libnpgpe are
// serialized by a mutex, so concurrent guards cannot lose the host's handler;
// while a guard is alive (the few allocations of a quadrotor's integrator), a
// GSL error raised by another thread of the host returns its status without
// calling the host's handler, and a host thread calling
// gsl_set_error_handler at that moment races with the guard.
#pragma once

#include <mutex>

#include <gsl/gsl_errno.h>

namespace libnpgpe::models {

class GslErrorGuard {
public:
    GslErrorGuard();
    ~GslErrorGuard();
    GslErrorGuard(const GslErrorGuard &) = delete;
    GslErrorGuard &operator=(const GslErrorGuard &) = delete;

private:
    std::lock_guard<std::mutex> lock_;
    gsl_error_handler_t *previous_;
};

} // namespace libnpgpe::models
