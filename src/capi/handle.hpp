// The opaque handles behind the C API's pointers. Each owns one object of the
// core or the models and the message of its last failure (guard.hpp's
// with_handle reads both); create_checked in guard.hpp makes them all.
#pragma once

#include <utility>

#include "capi/guard.hpp"
#include "core/engine.hpp"
#include "core/error.hpp"

namespace libnpgpe {

// The handle of a model: `object` built from the create function's arguments.
template <class Object>
struct Handle {
    Object object;
    mutable Error err;

    template <class... Args>
    explicit Handle(Args &&...args) : object(std::forward<Args>(args)...) {}
};

} // namespace libnpgpe

// The optimizer's handle names its object `engine`, as npgpe.cpp and
// checkpoint.cpp read it.
struct npgpe {
    libnpgpe::Engine engine;
    mutable libnpgpe::Error err;

    template <class... Args>
    explicit npgpe(Args &&...args) : engine(std::forward<Args>(args)...) {}
};

namespace libnpgpe {

// A getter of the optimizer into out (one value, or dim doubles):
// write(engine, out), NPGPE_EINVAL for NULL.
template <class T, class Write>
npgpe_status get_into(const npgpe *h, T *out, const char *name, Write &&write)
{
    return with_handle(h, &npgpe::engine, [&](const Engine &e, Error &err) {
        if (!out)
            return null_argument(err, name);
        write(e, out);
        return NPGPE_OK;
    });
}

// A getter of one value of the optimizer: *out = read(engine).
template <class T, class Read>
npgpe_status get_value(const npgpe *h, T *out, const char *name, Read &&read)
{
    return get_into(h, out, name, [&](const Engine &e, T *to) { *to = read(e); });
}

} // namespace libnpgpe
