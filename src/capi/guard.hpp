// The one place where C++ meets the C boundary: every exception is caught and
// turned into a status and a message.
#pragma once

#include <exception>
#include <new>

#include "core/error.hpp"

namespace libnpgpe {

template <class F>
npgpe_status guarded(Error &err, F &&body) noexcept
{
    try {
        err.clear();
        return body();
    } catch (const std::bad_alloc &) {
        return err.fail(NPGPE_ENOMEM, "out of memory");
    } catch (const std::exception &e) {
        return err.fail(NPGPE_EINTERNAL, "internal error: %s", e.what());
    } catch (...) {
        return err.fail(NPGPE_EINTERNAL, "internal error: unknown exception");
    }
}

} // namespace libnpgpe
