#include "models/gsl_error_guard.hpp"

namespace libnpgpe::models {

namespace {
std::mutex &guard_mutex()
{
    static std::mutex m;
    return m;
}
} // namespace

GslErrorGuard::GslErrorGuard() : lock_(guard_mutex()), previous_(gsl_set_error_handler_off()) {}

GslErrorGuard::~GslErrorGuard() { gsl_set_error_handler(previous_); }

} // namespace libnpgpe::models
