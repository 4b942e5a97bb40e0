#include "core/checkpoint.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

#include "core/checkpoint_describe.hpp"

namespace libnpgpe {

static_assert(std::numeric_limits<double>::is_iec559, "doubles are stored as IEEE-754 bits");
static_assert(PendingSamples::none == -1 && checkpoint_io::max_slots == PendingSamples::max_capacity,
              "checkpoint_io.hpp encodes slots as PendingSamples numbers them");
static_assert(NPGPE_ESTIMATOR_REGRESSION == 1, "the format's condition names the estimator by number");

using namespace checkpoint_io;

namespace {

constexpr unsigned char magic[8] = {'N', 'P', 'G', 'P', 'E', '\r', '\n', 0x1a};

// ---- CRC-32 (IEEE 802.3, polynomial 0xEDB88320 reflected) -----------------

struct CrcTable {
    std::uint32_t v[256];
    constexpr CrcTable() : v()
    {
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k)
                c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
            v[i] = c;
        }
    }
};
constexpr CrcTable crc_table;

std::uint32_t crc32(const unsigned char *p, std::size_t n) noexcept
{
    std::uint32_t c = 0xffffffffu;
    for (std::size_t i = 0; i < n; ++i)
        c = crc_table.v[(c ^ p[i]) & 0xffu] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

// Overflow-checked a * b + c for the size plausibility check.
bool mul_add(std::size_t a, std::size_t b, std::size_t c, std::size_t &out) noexcept
{
    std::size_t ab;
    return !__builtin_mul_overflow(a, b, &ab) && !__builtin_add_overflow(ab, c, &out);
}

// The fields `f` lists, named within `scope`.
template <class Io, class F>
void in(Io &io, const char *scope, F &&f)
{
    io.push(scope);
    f();
    io.pop();
}

} // namespace

// ---- the format, field by field ---------------------------------------------

template <class Io, class S>
void Checkpoint::shape_fields(Io &io, S &shape)
{
    io.method("shape.method", shape.method);
    io.count("shape.dim", shape.dim);
    io.count("shape.batch_size", shape.batch_size);
    io.count("shape.max_pending", shape.max_pending);
}

template <class Io>
void Engine::fields(Io &io)
{
    Options &o = opt_;
    options_fields(io, o, OptionBlob::HEAD);

    in(io, "distribution", [&] { dist_.fields(io); });
    io.f64s("sigma0", sigma0_, "dim");

    io.count("asked", asked_);
    io.count("told", told_);
    io.u64("seq", seq_);
    io.count("iteration", iteration_);
    io.slot("open_pair", open_pair_);
    io.small_enum("phase", phase_, candidates);

    in(io, "generator", [&] { rng_.fields(io); });
    in(io, "pending", [&] { pending_.fields(io); });
    in(io, "gradient", [&] { grad_.fields(io, "dim"); });
    in(io, "hessian", [&] { hess_.fields(io, "dh*dh"); });
    if (io.when("options.estimator == 1", o.estimator == NPGPE_ESTIMATOR_REGRESSION)) // zero sums otherwise
        regression_fields(io);
    io.end();

    // Step-length control between the phases of an iteration.
    search_.fields(io);

    last_.fields(io); // what the last step used

    // Version 2: the noise-aware Newton step and the estimates' standard
    // errors; stop criteria, best so far, bounds, sample reuse.
    if (io.since(2)) {
        options_fields(io, o, OptionBlob::SAFEGUARD);
        in(io, "gradient", [&] { grad_.variance_fields(io, "dim"); });
        in(io, "hessian", [&] { hess_.variance_fields(io, "dh*dh"); });
        last_.stderr_fields(io);
        in(io, "stop", [&] { stop_.fields(io); });
        in(io, "box", [&] { box_.fields(io, dim()); });
        reuse_fields(io);
    } else {
        options_fields(io, o, OptionBlob::SAFEGUARD); // reading version 1: what its library did
    }

    // Version 5: the samples of a batch of exact returns (Engine::sampling_size).
    if (io.since(5))
        io.count("exact_batch", exact_batch_);
    else
        exact_batch_ = o.antithetic ? 2 : 1; // what the libraries of versions 1 to 4 asked

    // Version 6: the limit on a line search's shortened steps for exact
    // returns, and the shortened steps of the search under way; whether
    // batches without information widen sigma.
    if (io.since(6)) {
        io.count("exact_shortenings", exact_shortenings_);
        in(io, "line_search", [&] { search_.line_search.shortening_fields(io); });
        io.flag("uninformed_widening", uninformed_widening_);
    } else {
        exact_shortenings_ = 0; // the libraries of versions 1 to 5 shortened down to min_t
        uninformed_widening_ = false; // and narrowed sigma after a batch without information
    }

    // Version 7: sigma shaped by the Hessian (options.sigma_shape).
    options_fields(io, o, OptionBlob::TAIL);

    // Version 8: the average of the means over the last fifth of the budget
    // (a handle loaded from an older blob has averaged none).
    if (io.since(8))
        in(io, "average", [&] { average_.fields(io); });

    // Version 9: a stalled local search restarted wide (core/stall_restart.hpp;
    // the libraries of versions 1 to 8 did not restart; the engine a blob
    // is read into is new, so that it has not restarted either).
    if (io.since(9))
        in(io, "restart", [&] { restart_.fields(io); });
    else if constexpr (Io::reading)
        restart_.enabled = false;

    // Version 10: the windows of the average mean without a budget (a handle
    // loaded from an older blob starts its first at the next grid point).
    if (io.since(10))
        in(io, "average", [&] { average_.window_fields(io); });
    else if constexpr (Io::reading)
        average_.skip_to(stop_.evaluations());

    // Version 11: the stages of the restarted search (the libraries of
    // versions 9 and 10 left sigma where the restart put it).
    if (io.since(11))
        in(io, "restart", [&] { restart_.stage_fields(io); });
    else if constexpr (Io::reading)
        restart_.stages = false;

    // Version 12: the restarted search moves the mean to the best sample
    // (the libraries of versions 9 to 11 moved it by its steps only).
    if (io.since(12))
        in(io, "restart", [&] { restart_.best_fields(io); });
    else if constexpr (Io::reading)
        restart_.to_best = false;
}

// The ring of reused samples, the noise estimate, the noise floor of sigma
// and the candidates' evaluations.
template <class Io>
void Engine::reuse_fields(Io &io)
{
    Options &o = opt_;
    options_fields(io, o, OptionBlob::REUSE);
    search_.evaluation_fields(io);
    in(io, "noise", [&] { noise_.fields(io); });
    search_.replicate_fields(io);
    io.f64s("floor_factor", floor_factor_, "dim");
    in(io, "regression", [&] { regr_.residual_fields(io); });
    if constexpr (Io::reading) {
        if (o.sample_reuse > SampleRing::max_capacity ||
            (o.sample_reuse && (o.method != NPGPE_NEWTON || dim() > RegressionEstimator::max_dim)))
            return io.fail("checkpoint holds a ring of %zu samples this handle cannot have", o.sample_reuse);
        if (io.ok() && ring_.capacity() != o.sample_reuse) {
            SampleRing fresh(dist_.dim(), o.sample_reuse); // may throw std::bad_alloc
            ring_ = std::move(fresh);
        }
    }
    in(io, "ring", [&] { ring_.fields(io); });
}

template <class Io>
void Engine::regression_fields(Io &io)
{
    if constexpr (Io::reading) {
        const std::size_t p = RegressionEstimator::coefficients(dim());
        // Version 2 may hold a batch smaller than p with sample reuse (checkpoint_check.cpp).
        if (opt_.method != NPGPE_NEWTON || dim() > RegressionEstimator::max_dim ||
            (batch_ < p && io.version() < 2))
            return io.fail("checkpoint holds the regression estimator for a method, dim %zu or "
                           "batch_size %zu it does not accept", dim(), batch_);
        if (!regr_.allocated()) {
            RegressionEstimator fresh(dist_.dim()); // may throw std::bad_alloc
            regr_ = std::move(fresh);
        }
    }
    in(io, "regression", [&] { regr_.fields(io); });
}

void Engine::reshape(std::size_t max_pending, std::size_t batch_size)
{
    if (pending_.capacity() != max_pending) {
        PendingSamples table(dist_.dim(), max_pending); // may throw std::bad_alloc
        pending_ = std::move(table);
    }
    batch_ = batch_size;
}

// A candidate's returns told so far: its samples asked, less those pending.
std::size_t Engine::told_to_candidate(std::size_t k) const noexcept
{
    const std::size_t m = evaluations();
    const std::size_t first = k * m, asked = asked_ > first ? std::min(asked_ - first, m) : 0;
    return phase_ == candidates ? asked - pending_.untold_between(first, first + m) : 0;
}

void Engine::recount_candidates() noexcept
{
    for (std::size_t k = 0; k < 2; ++k)
        search_.candidate_told[k] = told_to_candidate(k);
}

// ---- save -------------------------------------------------------------------

Checkpoint::Shape Checkpoint::shape_of(const Engine &e) noexcept
{
    Shape shape;
    shape.method = e.options().method;
    shape.dim = e.dim();
    shape.batch_size = e.batch_size();
    shape.max_pending = e.max_pending();
    shape.version = format_version;
    return shape;
}

// The field lists take the engine by reference, since one list also reads;
// the writer and the sizer only read through it.
std::size_t Checkpoint::size(const Engine &e) noexcept
{
    Sizer io(nullptr, format_version);
    Shape shape = shape_of(e);
    shape_fields(io, shape);
    const_cast<Engine &>(e).fields(io);
    return header_size + io.written() + trailer_size;
}

npgpe_status Checkpoint::save(const Engine &e, unsigned char *out, Error &) noexcept
{
    const std::size_t total = size(e);
    std::memcpy(out, magic, sizeof magic);
    put_le(out + 8, format_version, 4);
    put_le(out + 12, total - header_size - trailer_size, 8);
    Writer io(out + header_size, format_version);
    Shape shape = shape_of(e);
    shape_fields(io, shape);
    const_cast<Engine &>(e).fields(io);
    put_le(out + total - trailer_size, crc32(out, total - trailer_size), 4);
    return NPGPE_OK;
}

// ---- load -------------------------------------------------------------------

npgpe_status Checkpoint::read_shape(const unsigned char *in, std::size_t len, Shape &shape,
                                    Error &err) noexcept
{
    if (len < header_size + trailer_size)
        return err.fail(NPGPE_ECORRUPT, "checkpoint is truncated: %zu bytes, fewer than its "
                        "%zu-byte envelope", len, header_size + trailer_size);
    if (std::memcmp(in, magic, sizeof magic) != 0)
        return err.fail(NPGPE_ECORRUPT, "not a libnpgpe checkpoint (no \"NPGPE\" magic)");
    const std::uint64_t version = get_le(in + 8, 4);
    if (version < 1 || version > format_version)
        return err.fail(NPGPE_ECORRUPT, "checkpoint format version %" PRIu64 "; this library "
                        "reads versions 1 to %" PRIu32, version, format_version);
    const std::uint64_t payload = get_le(in + 12, 8);
    if (payload != len - header_size - trailer_size)
        return err.fail(NPGPE_ECORRUPT, "checkpoint is truncated or extended: its header says %"
                        PRIu64 " payload bytes, the buffer holds %zu", payload,
                        len - header_size - trailer_size);
    const std::uint32_t stored = static_cast<std::uint32_t>(get_le(in + len - trailer_size, 4));
    const std::uint32_t computed = crc32(in, len - trailer_size);
    if (stored != computed)
        return err.fail(NPGPE_ECORRUPT, "checkpoint checksum mismatch (stored %08" PRIx32
                        ", computed %08" PRIx32 "): the blob is damaged", stored, computed);

    shape.version = static_cast<std::uint32_t>(version);
    Reader io(in + header_size, len - header_size - trailer_size, header_size, shape.version, err);
    shape_fields(io, shape);
    if (!io.ok())
        return NPGPE_ECORRUPT;
    if (shape.dim == 0)
        return err.fail(NPGPE_ECORRUPT, "checkpoint holds dim 0");
    if (shape.max_pending < 1 || shape.max_pending > PendingSamples::max_capacity)
        return err.fail(NPGPE_ECORRUPT, "checkpoint holds max_pending %zu outside [1, %zu]",
                        shape.max_pending, PendingSamples::max_capacity);
    if (shape.method == NPGPE_NEWTON && shape.dim > Engine::max_newton_dim)
        return err.fail(NPGPE_ECORRUPT, "checkpoint holds dim %zu, beyond Newton PGPE's %zu",
                        shape.dim, Engine::max_newton_dim);
    // Every dim- and dim^2-sized array is stored: a dim that the payload
    // cannot hold is refused before anything is allocated for it.
    const std::size_t dh = shape.method == NPGPE_NEWTON ? shape.dim : 0;
    std::size_t vec_bytes = 0, mat_bytes = 0, least = 0;
    if (!mul_add(shape.dim, 7 * 8, 0, vec_bytes) || !mul_add(dh, dh * 3 * 8, vec_bytes, mat_bytes) ||
        !mul_add(1, mat_bytes, 0, least) || least > io.remaining())
        return err.fail(NPGPE_ECORRUPT, "checkpoint holds dim %zu, more than its %zu payload "
                        "bytes can describe", shape.dim, io.remaining());
    return NPGPE_OK;
}

npgpe_status Checkpoint::restore(const unsigned char *in, std::size_t len, const Shape &shape,
                                 Engine &e, Error &err)
{
    e.reshape(shape.max_pending, shape.batch_size);

    Reader io(in + header_size, len - header_size - trailer_size, header_size, shape.version, err);
    Shape again;
    shape_fields(io, again);
    e.fields(io);
    if (!io.ok())
        return NPGPE_ECORRUPT;
    if (io.remaining() != 0)
        return err.fail(NPGPE_ECORRUPT, "checkpoint has %zu bytes after its last field", io.remaining());
    Error scratch;
    if (const char *what = e.inconsistency(scratch))
        return err.fail(NPGPE_ECORRUPT, "checkpoint is inconsistent: %s", what);
    e.recount_candidates();
    return NPGPE_OK;
}

// The field listings of docs/checkpoint-format.md (checkpoint_format.cpp).
template void Checkpoint::shape_fields(Describe &, Shape &);
template void Engine::fields(Describe &);

} // namespace libnpgpe
