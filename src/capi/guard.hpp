// The one place where C++ meets the C boundary: every exception is caught and
// turned into a status and a message.
#pragma once

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <type_traits>
#include <utility>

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

// *out = new T(args...) for the create functions, which have no handle to
// carry a message: allocation failure is NPGPE_ENOMEM, any other exception
// NPGPE_EINTERNAL, and *out is left as it was.
template <class T, class... Args>
npgpe_status create_handle(T **out, Args &&...args) noexcept
{
    try {
        *out = new T(std::forward<Args>(args)...);
        return NPGPE_OK;
    } catch (const std::bad_alloc &) {
        return NPGPE_ENOMEM;
    } catch (...) {
        return NPGPE_EINTERNAL;
    }
}

// The create functions and their validate twins run the same `check(err)`:
// create_checked makes the handle if it passes, explain writes its message.
template <class T, class Check, class... Args>
npgpe_status create_checked(T **out, Check &&check, Args &&...args) noexcept
{
    if (!out)
        return NPGPE_EINVAL;
    *out = nullptr;
    Error scratch;
    if (const npgpe_status s = guarded(scratch, [&] { return check(scratch); }))
        return s;
    return create_handle(out, std::forward<Args>(args)...);
}

template <class Check>
npgpe_status explain(char *msg, std::size_t msg_cap, Check &&check) noexcept
{
    Error err;
    const npgpe_status s = guarded(err, [&] { return check(err); });
    if (msg && msg_cap > 0)
        std::snprintf(msg, msg_cap, "%s", err.text());
    return s;
}

// Runs body(h->*object, h->err) on a non-NULL handle, error cleared and every
// exception caught; a NULL handle is NPGPE_EINVAL. `object` may be a member of
// a base of H (handle.hpp's Handle).
template <class H, class C, class Object, class F>
npgpe_status with_handle(H *h, Object C::*object, F &&body) noexcept
{
    if (!h)
        return NPGPE_EINVAL;
    return guarded(h->err, [&] { return body(h->*object, h->err); });
}

inline npgpe_status null_argument(Error &err, const char *name) noexcept
{
    return err.fail(NPGPE_EINVAL, "%s is NULL", name);
}

// The integer a C caller passed as an enum, read without loading an
// out-of-range value as the C++ enum type (which would be undefined).
template <class E>
long raw_enum(const E &e) noexcept
{
    std::underlying_type_t<E> raw;
    std::memcpy(&raw, &e, sizeof raw);
    return long(raw);
}

// The text of an enumeration value (raw_enum), from a table of its values.
struct Name {
    long value;
    const char *text;
};

template <std::size_t N>
const char *name_of(long value, const Name (&table)[N], const char *unknown) noexcept
{
    for (const Name &n : table)
        if (n.value == value)
            return n.text;
    return unknown;
}

} // namespace libnpgpe
