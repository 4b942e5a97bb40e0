// The opaque handles behind the C API's pointers. Each owns one object of the
// core or the models and the message of its last failure (guard.hpp's
// with_handle reads both); create_checked in guard.hpp makes them all.
#pragma once

#include <utility>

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
