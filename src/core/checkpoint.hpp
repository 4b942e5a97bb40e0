// The checkpoint of an engine: a versioned, checksummed image of its whole
// state in an explicit little-endian encoding, from which a loaded engine
// continues bit-identically (same samples, same ids, same steps).
//
// Layout (every integer little-endian, every double its IEEE-754 bits as a u64):
//   magic "NPGPE\r\n\x1a" (8) | format version u32 | payload length u64 |
//   payload | CRC-32 (IEEE 802.3, reflected) of all bytes before it, u32
// The payload is the shape (what the engine is constructed with) followed by
// the state; both are listed, field by field and in order, in one place:
// shape_fields() and state_fields() in checkpoint.cpp, used by the writer, the
// size counter and the reader alike.
//
// To add a field: bump format_version, append the field where it belongs in
// state_fields() as `if (io.version() >= N) io.f64(e.new_field_);`, and give
// it, in the engine's constructor, the value an older blob must load with.
// Blobs of every version from 1 to format_version stay readable.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/engine.hpp"
#include "core/error.hpp"

namespace libnpgpe {

class Checkpoint {
public:
    static constexpr std::uint32_t format_version = 2;
    static constexpr std::size_t header_size = 20, trailer_size = 4;

    // What an engine is constructed with before restore() overwrites its state.
    struct Shape {
        npgpe_method method = NPGPE_NEWTON;
        std::size_t dim = 0, batch_size = 0, max_pending = 0;
        std::uint32_t version = 0; // of the blob
    };

    // Bytes of the blob of `e`.
    static std::size_t size(const Engine &e) noexcept;

    // Writes the blob of `e`, size(e) bytes, to `out`. Allocates nothing.
    // NPGPE_EINTERNAL if the linked GSL's mt19937 state is not laid out as expected.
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

private:
    static Shape shape_of(const Engine &e) noexcept;
    static npgpe_status read_shape(const unsigned char *in, std::size_t len, Shape &shape,
                                   Error &err) noexcept;
    static npgpe_status restore(const unsigned char *in, std::size_t len, const Shape &shape,
                                Engine &e, Error &err);
    static npgpe_status check_state(const Engine &e, Error &err);

    template <class Io, class S> static void shape_fields(Io &io, S &shape);
    template <class Io, class E> static void state_fields(Io &io, E &e);
    template <class Io, class P> static void pending_fields(Io &io, P &p);
    template <class Io, class S> static void estimator_fields(Io &io, S &est);
    template <class Io, class S> static void variance_fields(Io &io, S &est);
    template <class Io, class G> static void generator_fields(Io &io, G &gen);
    template <class Io, class E> static void regression_fields(Io &io, E &e);
    template <class Io, class B> static void bounds_fields(Io &io, B &box, std::size_t dim);
    template <class Io, class S> static void stop_fields(Io &io, S &stop);
    template <class Io, class E> static void reuse_fields(Io &io, E &e); // version 2
};

} // namespace libnpgpe
