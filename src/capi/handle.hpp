// The opaque handle behind `npgpe *`, shared by the C shims that need its
// layout (npgpe.cpp, checkpoint.cpp).
#pragma once

#include <utility>

#include "core/engine.hpp"
#include "core/error.hpp"

struct npgpe {
    libnpgpe::Engine engine;
    mutable libnpgpe::Error err;

    template <class... Args>
    explicit npgpe(Args &&...args) : engine(std::forward<Args>(args)...) {}
};
