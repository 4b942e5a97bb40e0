// The checkpoint of an engine: a versioned, checksummed image of its whole
// state in an explicit little-endian encoding, from which a loaded engine
// continues bit-identically (same samples, same ids, same steps).
//
// The format is specified in docs/checkpoint-format.md, whose field listings
// are printed by describe() from the same field lists that write and read a
// blob: shape_fields() and Engine::fields() in checkpoint.cpp, which call each
// component's fields() (the ends they run on: core/checkpoint_io.hpp).
// After a read, Engine::inconsistency() (checkpoint_check.cpp) runs each
// component's check() and the checks that tie components to one another.
//
// To add a field: bump format_version, append the field where it belongs as
// `if (io.since(N)) io.f64("name", new_field_);` (in the component that owns it), give it, in the engine's
// constructor, the value an older blob must load with, and regenerate the
// document (checkpoint_format --update docs/checkpoint-format.md).
// Blobs of every version from 1 to format_version stay readable.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "core/error.hpp"

namespace libnpgpe {

class Checkpoint {
public:
    static constexpr std::uint32_t format_version = 12;
    static constexpr std::size_t header_size = 20, trailer_size = 4;

    // What an engine is constructed with before restore() overwrites its state.
    struct Shape {
        npgpe_method method = NPGPE_NEWTON;
        std::size_t dim = 0, batch_size = 0, max_pending = 0;
        std::uint32_t version = 0; // of the blob
    };

    // Bytes of the blob of `e`.
    static std::size_t size(const Engine &e) noexcept;

    // Writes the blob of `e`, size(e) bytes, to `out`. Allocates nothing;
    // always NPGPE_OK.
    static npgpe_status save(const Engine &e, unsigned char *out, Error &err) noexcept;

    // Validates a blob and builds the engine it describes with
    // `make(method, dim, mean0, sigma, batch_size, seed) -> Engine &`, which
    // may throw std::bad_alloc (so may this). NPGPE_OK, or NPGPE_ECORRUPT with
    // a message, after which the engine `make` returned holds garbage and must
    // be destroyed unused. Allocation is bounded by the blob's length but for
    // the pending table, which is the size the saved handle had.
    template <class Make>
    static npgpe_status load(const unsigned char *in, std::size_t len, Make &&make, Error &err)
    {
        Shape shape;
        if (npgpe_status s = read_shape(in, len, shape, err))
            return s;
        // Placeholders that pass Engine::validate; restore() overwrites them,
        // and the pending table is sized from max_pending.
        const std::vector<double> ones(shape.dim, 1.0);
        Engine &e = make(shape.method, shape.dim, ones.data(), ones.data(),
                         std::max<std::size_t>(shape.max_pending, 2), std::uint64_t(0));
        return restore(in, len, shape, e, err);
    }

    // The field listing of format `version` (1 to format_version), as
    // docs/checkpoint-format.md shows it, or "" with a message in err if a
    // field list and its description disagree. Allocates (may throw std::bad_alloc).
    static std::string describe(std::uint32_t version, Error &err);

private:
    static Shape shape_of(const Engine &e) noexcept;
    static npgpe_status read_shape(const unsigned char *in, std::size_t len, Shape &shape,
                                   Error &err) noexcept;
    static npgpe_status restore(const unsigned char *in, std::size_t len, const Shape &shape,
                                Engine &e, Error &err);

    template <class Io, class S> static void shape_fields(Io &io, S &shape);
};

} // namespace libnpgpe
