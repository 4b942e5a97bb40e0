#include "core/checkpoint.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#include <gsl/gsl_rng.h>

namespace libnpgpe {

static_assert(std::numeric_limits<double>::is_iec559, "doubles are stored as IEEE-754 bits");

namespace {

constexpr unsigned char magic[8] = {'N', 'P', 'G', 'P', 'E', '\r', '\n', 0x1a};
constexpr std::uint32_t no_slot = 0xffffffffu; // PendingSamples::none on disk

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

std::uint64_t get_le(const unsigned char *p, int bytes) noexcept
{
    std::uint64_t v = 0;
    for (int i = bytes; i-- > 0;)
        v = (v << 8) | p[i];
    return v;
}

void put_le(unsigned char *p, std::uint64_t v, int bytes) noexcept
{
    for (int i = 0; i < bytes; ++i, v >>= 8)
        p[i] = static_cast<unsigned char>(v & 0xffu);
}

std::uint64_t double_bits(double x) noexcept
{
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
}

double bits_double(std::uint64_t u) noexcept
{
    double x;
    std::memcpy(&x, &u, sizeof x);
    return x;
}

// ---- GSL's mt19937 state (gsl/rng/mt.c: mt_state_t) ------------------------

constexpr int mt_n = 624;
struct Mt19937State {
    unsigned long mt[mt_n];
    int mti;
};

// The state of `r`, or nullptr if r is not GSL's mt19937 as this file knows it.
Mt19937State *mt_state(const gsl_rng *r) noexcept
{
    if (!r || r->type != gsl_rng_mt19937 || gsl_rng_size(r) != sizeof(Mt19937State))
        return nullptr;
    return static_cast<Mt19937State *>(gsl_rng_state(r));
}

// ---- the three ends of state_fields() ---------------------------------------
// Each field goes through one of these calls; a writer takes values, the
// reader references it fills, checking the range each type allows.

template <bool Counting>
class Out {
public:
    static constexpr bool reading = false;
    explicit Out(unsigned char *p) noexcept : p_(p) {}
    std::uint32_t version() const noexcept { return Checkpoint::format_version; }
    std::size_t written() const noexcept { return n_; }

    void uint(std::uint64_t v, int bytes) noexcept
    {
        if (!Counting)
            put_le(p_ + n_, v, bytes);
        n_ += static_cast<std::size_t>(bytes);
    }
    void u8(unsigned char v) noexcept { uint(v, 1); }
    void u32(std::uint32_t v) noexcept { uint(v, 4); }
    void u64(std::uint64_t v) noexcept { uint(v, 8); }
    void count(std::size_t v) noexcept { uint(v, 8); }
    void i32(int v) noexcept { uint(static_cast<std::uint32_t>(v), 4); }
    void flag(bool v) noexcept { uint(v ? 1 : 0, 1); }
    void byte_flag(unsigned char v) noexcept { uint(v ? 1 : 0, 1); }
    void method(npgpe_method m) noexcept { uint(static_cast<std::uint32_t>(m), 4); }
    void baseline(npgpe_baseline b) noexcept { uint(static_cast<std::uint32_t>(b), 1); }
    template <class T>
    void small_enum(T v, unsigned) noexcept { uint(static_cast<std::uint64_t>(v), 1); }
    void slot(std::int32_t s) noexcept { uint(s < 0 ? no_slot : static_cast<std::uint32_t>(s), 4); }
    void word32(unsigned long w) noexcept { uint(w & 0xffffffffu, 4); }
    void f64(double x) noexcept { uint(double_bits(x), 8); }
    template <class Dense>
    void f64s(const Dense &a) noexcept
    {
        for (Eigen::Index i = 0; i < a.size(); ++i)
            f64(a.data()[i]);
    }

private:
    unsigned char *p_;
    std::size_t n_ = 0;
};
using Writer = Out<false>;
using Sizer = Out<true>;

class Reader {
public:
    static constexpr bool reading = true;
    Reader(const unsigned char *p, std::size_t n, std::uint32_t version, Error &err) noexcept
        : p_(p), n_(n), version_(version), err_(err)
    {
    }
    std::uint32_t version() const noexcept { return version_; }
    bool ok() const noexcept { return ok_; }
    std::size_t remaining() const noexcept { return n_ - pos_; }

    // Records the first failure only; later reads then yield zeros.
    void fail(const char *fmt, ...) noexcept __attribute__((format(printf, 2, 3)))
    {
        if (ok_) {
            char text[256];
            va_list ap;
            va_start(ap, fmt);
            std::vsnprintf(text, sizeof text, fmt, ap);
            va_end(ap);
            err_.fail(NPGPE_ECORRUPT, "%s", text);
        }
        ok_ = false;
    }

    std::uint64_t uint(int bytes) noexcept
    {
        if (!ok_)
            return 0;
        if (remaining() < static_cast<std::size_t>(bytes)) {
            fail("checkpoint is truncated: a field at byte %zu runs past the payload",
                 pos_ + Checkpoint::header_size);
            return 0;
        }
        const std::uint64_t v = get_le(p_ + pos_, bytes);
        pos_ += static_cast<std::size_t>(bytes);
        return v;
    }
    void u8(unsigned char &v) noexcept { v = static_cast<unsigned char>(uint(1)); }
    void u32(std::uint32_t &v) noexcept { v = static_cast<std::uint32_t>(uint(4)); }
    void u64(std::uint64_t &v) noexcept { v = uint(8); }
    void count(std::size_t &v) noexcept
    {
        const std::uint64_t u = uint(8);
        if (u > std::numeric_limits<std::size_t>::max())
            fail("checkpoint holds a count of %" PRIu64 ", too large for this platform", u);
        v = static_cast<std::size_t>(u);
    }
    void i32(int &v) noexcept
    {
        const std::uint32_t u = static_cast<std::uint32_t>(uint(4));
        v = u > 0x7fffffffu ? -static_cast<int>(~u) - 1 : static_cast<int>(u);
    }
    void flag(bool &v) noexcept { v = boolean(); }
    void byte_flag(unsigned char &v) noexcept { v = boolean() ? 1 : 0; }
    void method(npgpe_method &m) noexcept
    {
        const std::uint64_t u = uint(4);
        if (u > NPGPE_NEWTON)
            fail("checkpoint holds an unknown method %" PRIu64, u);
        m = static_cast<npgpe_method>(u <= NPGPE_NEWTON ? u : 0);
    }
    void baseline(npgpe_baseline &b) noexcept
    {
        const std::uint64_t u = uint(1);
        if (u > NPGPE_BASELINE_OPTIMAL)
            fail("checkpoint holds an unknown baseline %" PRIu64, u);
        b = static_cast<npgpe_baseline>(u <= NPGPE_BASELINE_OPTIMAL ? u : 0);
    }
    // An enumeration stored in one byte, valid from 0 to max.
    template <class T>
    void small_enum(T &v, unsigned max) noexcept
    {
        const std::uint64_t u = uint(1);
        if (u > max)
            fail("checkpoint holds %" PRIu64 " for a setting whose values end at %u", u, max);
        v = static_cast<T>(u <= max ? u : 0);
    }
    void slot(std::int32_t &s) noexcept
    {
        const std::uint64_t u = uint(4);
        if (u != no_slot && u >= PendingSamples::max_capacity)
            fail("checkpoint holds a slot %" PRIu64 " beyond the largest table", u);
        s = (u == no_slot || u >= PendingSamples::max_capacity) ? PendingSamples::none
                                                                : static_cast<std::int32_t>(u);
    }
    void word32(unsigned long &w) noexcept { w = static_cast<unsigned long>(uint(4)); }
    void f64(double &x) noexcept { x = bits_double(uint(8)); }
    template <class Dense>
    void f64s(Dense &a) noexcept
    {
        for (Eigen::Index i = 0; i < a.size(); ++i)
            f64(a.data()[i]);
    }

private:
    bool boolean() noexcept
    {
        const std::uint64_t u = uint(1);
        if (u > 1)
            fail("checkpoint holds a flag of value %" PRIu64, u);
        return u == 1;
    }

    const unsigned char *p_;
    std::size_t n_, pos_ = 0;
    std::uint32_t version_;
    Error &err_;
    bool ok_ = true;
};

// Overflow-checked a * b + c for the size plausibility check.
bool mul_add(std::size_t a, std::size_t b, std::size_t c, std::size_t &out) noexcept
{
    std::size_t ab;
    return !__builtin_mul_overflow(a, b, &ab) && !__builtin_add_overflow(ab, c, &out);
}

template <class Dense>
bool has_nan(const Dense &a) noexcept
{
    for (Eigen::Index i = 0; i < a.size(); ++i)
        if (std::isnan(a.data()[i]))
            return true;
    return false;
}

} // namespace

// ---- the format, field by field ---------------------------------------------

template <class Io, class S>
void Checkpoint::shape_fields(Io &io, S &shape)
{
    io.method(shape.method);
    io.count(shape.dim);
    io.count(shape.batch_size);
    io.count(shape.max_pending);
}

template <class Io, class E>
void Checkpoint::state_fields(Io &io, E &e)
{
    auto &o = e.opt_;
    options_fields(io, o, OptionBlob::HEAD);

    io.f64s(e.dist_.mu);
    io.f64s(e.dist_.sigma);
    io.f64s(e.sigma0_);

    io.count(e.asked_);
    io.count(e.told_);
    io.u64(e.seq_);
    io.count(e.iteration_);
    io.slot(e.open_pair_);
    io.small_enum(e.phase_, Engine::candidates);

    generator_fields(io, e.rng_);
    pending_fields(io, e.pending_);
    estimator_fields(io, e.grad_);
    estimator_fields(io, e.hess_);
    if (o.estimator == NPGPE_ESTIMATOR_REGRESSION) // its sums are all zero otherwise
        regression_fields(io, e);

    // Step-length control between the phases of an iteration.
    io.f64s(e.direction_);
    io.f64(e.slope_);
    io.f64(e.tried_fraction_);
    io.f64(e.predicted_);
    io.flag(e.f0_known_);
    io.f64(e.f0_);
    io.f64(e.candidate_mean_[0]);
    io.f64(e.candidate_mean_[1]);
    auto &ls = e.line_search_;
    io.f64(ls.slope_);
    io.f64(ls.f0_);
    io.f64(ls.t_[0]);
    io.f64(ls.t_[1]);
    io.count(ls.count_);
    io.small_enum(ls.mode_, LineSearch::backtracking);
    io.f64(ls.best_t_);
    io.f64(ls.best_f_);
    auto &tr = e.trust_region_;
    io.f64(tr.radius_);
    io.f64(tr.tried_);
    io.f64(tr.length_);

    io.f64s(e.last_gradient_);
    io.f64s(e.last_hessian_);
    io.f64(e.last_b_grad_);
    io.f64(e.last_b_hess_);
    io.u32(e.last_flags_);
    io.f64(e.last_t_);

    // Version 2: the noise-aware Newton step and the estimates' standard
    // errors; stop criteria, best so far, bounds.
    options_fields(io, o, OptionBlob::SAFEGUARD); // version 1: what its library did
    if (io.version() >= 2) {
        variance_fields(io, e.grad_);
        variance_fields(io, e.hess_);
        io.f64s(e.last_gradient_se_);
        io.f64s(e.last_hessian_se_);
        stop_fields(io, e.stop_);
        bounds_fields(io, e.box_, e.dim());
        reuse_fields(io, e);
    }
}

template <class Io, class S>
void Checkpoint::variance_fields(Io &io, S &est)
{
    io.count(est.n_other_);
    io.f64(est.sum_Rww_other_);
    io.f64(est.sum_ww_other_);
    io.f64s(est.sum_w2_);
    io.f64s(est.sum_w2R_);
    io.f64s(est.sum_w2RR_);
}

template <class Io, class S>
void Checkpoint::stop_fields(Io &io, S &stop)
{
    io.u64(stop.max_evaluations);
    io.f64(stop.target);
    io.f64(stop.xtol);
    io.count(stop.patience);
    io.u64(stop.evaluations_);
    io.flag(stop.has_best_);
    io.f64(stop.best_);
    io.f64s(stop.best_theta_);
    io.f64(stop.last_step_);
    io.count(stop.stale_);
    io.flag(stop.improved_);
}

// A flag, then the bounds if they were ever set.
template <class Io, class B>
void Checkpoint::bounds_fields(Io &io, B &box, std::size_t dim)
{
    bool set = box.dim() == dim;
    io.flag(set);
    if constexpr (Io::reading) {
        if (!set || !io.ok())
            return;
        box.lower_.resize(static_cast<Eigen::Index>(dim)); // may throw std::bad_alloc
        box.upper_.resize(static_cast<Eigen::Index>(dim));
    } else if (!set) {
        return;
    }
    io.f64s(box.lower_);
    io.f64s(box.upper_);
    if constexpr (Io::reading) {
        if (BoxTransform::first_invalid(dim, box.lower_.data(), box.upper_.data()) >= 0)
            return io.fail("checkpoint holds invalid bounds");
        box.set(dim, box.lower_.data(), box.upper_.data()); // recomputes active_
    }
}

// The ring of reused samples (its filled slots are 0 .. count - 1), the noise
// estimate, the noise floor of sigma and the candidates' evaluations.
template <class Io, class E>
void Checkpoint::reuse_fields(Io &io, E &e)
{
    auto &o = e.opt_;
    options_fields(io, o, OptionBlob::REUSE);
    io.count(e.evaluations_);
    io.f64(e.noise_.sum_);
    io.f64(e.noise_.dof_);
    io.f64(e.noise_.rep_sum_);
    io.f64(e.noise_.rep_dof_);
    io.f64(e.candidate_m2_[0]);
    io.f64(e.candidate_m2_[1]);
    io.f64s(e.floor_factor_);
    io.f64(e.regr_.rr_);
    if constexpr (Io::reading) {
        if (o.sample_reuse > SampleRing::max_capacity ||
            (o.sample_reuse && (o.method != NPGPE_NEWTON || e.dim() > RegressionEstimator::max_dim)))
            return io.fail("checkpoint holds a ring of %zu samples this handle cannot have", o.sample_reuse);
        if (io.ok() && e.ring_.capacity() != o.sample_reuse) {
            SampleRing fresh(e.dist_.dim(), o.sample_reuse); // may throw std::bad_alloc
            e.ring_ = std::move(fresh);
        }
    }
    auto &r = e.ring_;
    io.count(r.head_);
    io.count(r.count_);
    if constexpr (Io::reading) {
        if (r.count_ > r.capacity() || (r.count_ < r.capacity() && r.head_ != r.count_) ||
            (r.capacity() > 0 && r.head_ >= r.capacity()))
            return io.fail("checkpoint's sample ring holds %zu samples at %zu in %zu slots", r.count_,
                           r.head_, r.capacity());
    }
    for (std::size_t k = 0; k < r.count_; ++k) {
        for (Eigen::Index i = 0; i < r.theta_.rows(); ++i)
            io.f64(r.theta_(i, static_cast<Eigen::Index>(k)));
        io.f64(r.ret_[static_cast<Eigen::Index>(k)]);
    }
}

// The normal equations: only the upper triangle of the Gram matrix is state
// (estimate() mirrors it into the lower one before each solve).
template <class Io, class E>
void Checkpoint::regression_fields(Io &io, E &e)
{
    if constexpr (Io::reading) {
        const std::size_t p = RegressionEstimator::coefficients(e.dim());
        // Version 2 may hold a batch smaller than p with sample reuse (check_state).
        if (e.opt_.method != NPGPE_NEWTON || e.dim() > RegressionEstimator::max_dim ||
            (e.batch_ < p && io.version() < 2))
            return io.fail("checkpoint holds the regression estimator for a method, dim %zu or "
                           "batch_size %zu it does not accept", e.dim(), e.batch_);
        if (!e.regr_.allocated()) {
            RegressionEstimator fresh(e.dist_.dim()); // may throw std::bad_alloc
            e.regr_ = std::move(fresh);
        }
    }
    auto &r = e.regr_;
    io.count(r.n_);
    io.f64(r.scale_.ref_);
    io.i32(r.scale_.exponent_);
    for (Eigen::Index j = 0; j < r.gram_.cols(); ++j)
        for (Eigen::Index i = 0; i <= j; ++i)
            io.f64(r.gram_(i, j));
    io.f64s(r.rhs_);
}

template <class Io, class G>
void Checkpoint::generator_fields(Io &io, G &gen)
{
    // The words of mt19937 are 32-bit whatever the width of unsigned long.
    Mt19937State *st = mt_state(gen.raw()); // checked non-null by save() and restore()
    for (unsigned long &w : st->mt)
        io.word32(w);
    std::uint32_t mti = static_cast<std::uint32_t>(st->mti);
    io.u32(mti);
    if constexpr (Io::reading) {
        if (mti > static_cast<std::uint32_t>(mt_n))
            io.fail("checkpoint holds a generator position %" PRIu32 " beyond %d", mti, mt_n);
        st->mti = mti > static_cast<std::uint32_t>(mt_n) ? mt_n : static_cast<int>(mti);
    }
}

// Only occupied slots are stored, in increasing order, then the stack of free
// slots, whose bottom is usually the run capacity-1, capacity-2, ... left by
// release_all() and is stored as its length.
template <class Io, class P>
void Checkpoint::pending_fields(Io &io, P &p)
{
    const std::size_t cap = p.capacity();
    const Eigen::Index dim = p.z_.rows();
    std::uint64_t in_use = p.in_use();
    io.u64(in_use);
    if constexpr (Io::reading) {
        if (in_use > cap)
            return io.fail("checkpoint holds %" PRIu64 " pending samples in a table of %zu", in_use, cap);
    }
    std::size_t cursor = 0, previous = 0;
    for (std::uint64_t k = 0; k < in_use; ++k) {
        std::uint32_t slot = 0;
        if constexpr (!Io::reading) {
            while (p.ids_[cursor] == 0)
                ++cursor;
            slot = static_cast<std::uint32_t>(cursor++);
        }
        io.u32(slot);
        if constexpr (Io::reading) {
            if (!io.ok())
                return;
            if (slot >= cap || (k > 0 && slot <= previous))
                return io.fail("checkpoint's pending table lists slot %" PRIu32 " out of order "
                               "or beyond its capacity %zu", slot, cap);
            previous = slot;
        }
        io.u64(p.ids_[slot]);
        io.count(p.index_[slot]);
        io.byte_flag(p.told_[slot]);
        io.f64(p.ret_[slot]);
        io.slot(p.partner_[slot]);
        for (Eigen::Index i = 0; i < dim; ++i)
            io.f64(p.z_(i, static_cast<Eigen::Index>(slot)));
        if constexpr (Io::reading) {
            if (p.ids_[slot] == 0)
                return io.fail("checkpoint's pending slot %" PRIu32 " has id 0", slot);
        }
    }

    std::uint64_t run = 0;
    if constexpr (!Io::reading)
        while (run < p.free_.size() && p.free_[run] == static_cast<std::int32_t>(cap - 1 - run))
            ++run;
    std::uint64_t rest = p.free_.size() - run;
    io.u64(run);
    io.u64(rest);
    if constexpr (Io::reading) {
        if (!io.ok())
            return;
        if (run > cap || rest > cap || run + rest != cap - in_use)
            return io.fail("checkpoint's free list (%" PRIu64 " + %" PRIu64 " slots) does not "
                           "complement %" PRIu64 " pending in %zu", run, rest, in_use, cap);
        p.free_.clear(); // its capacity stays reserved
        for (std::uint64_t i = 0; i < run; ++i)
            p.free_.push_back(static_cast<std::int32_t>(cap - 1 - i));
    }
    for (std::uint64_t i = 0; i < rest; ++i) {
        std::uint32_t s = 0;
        if constexpr (!Io::reading)
            s = static_cast<std::uint32_t>(p.free_[run + i]);
        io.u32(s);
        if constexpr (Io::reading) {
            if (!io.ok())
                return;
            if (s >= cap)
                return io.fail("checkpoint's free list holds slot %" PRIu32 " beyond %zu", s, cap);
            p.free_.push_back(static_cast<std::int32_t>(s));
        }
    }
}

template <class Io, class S>
void Checkpoint::estimator_fields(Io &io, S &est)
{
    io.count(est.n_);
    io.i32(est.scale_.exponent_);
    io.f64(est.scale_.ref_);
    io.f64(est.sum_Rww_);
    io.f64(est.sum_ww_);
    io.f64s(est.sum_wR_);
    io.f64s(est.sum_w_);
}

// ---- save -------------------------------------------------------------------

Checkpoint::Shape Checkpoint::shape_of(const Engine &e) noexcept
{
    Shape shape;
    shape.method = e.opt_.method;
    shape.dim = e.dim();
    shape.batch_size = e.batch_;
    shape.max_pending = e.pending_.capacity();
    shape.version = format_version;
    return shape;
}

std::size_t Checkpoint::size(const Engine &e) noexcept
{
    Sizer io(nullptr);
    const Shape shape = shape_of(e);
    shape_fields(io, shape);
    state_fields(io, e);
    return header_size + io.written() + trailer_size;
}

npgpe_status Checkpoint::save(const Engine &e, unsigned char *out, Error &err) noexcept
{
    if (!mt_state(e.rng_.raw()))
        return err.fail(NPGPE_EINTERNAL, "the linked GSL's mt19937 is not laid out as libnpgpe "
                        "expects; its state cannot be saved");
    const std::size_t total = size(e);
    std::memcpy(out, magic, sizeof magic);
    put_le(out + 8, format_version, 4);
    put_le(out + 12, total - header_size - trailer_size, 8);
    Writer io(out + header_size);
    const Shape shape = shape_of(e);
    shape_fields(io, shape);
    state_fields(io, e);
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
    Reader io(in + header_size, len - header_size - trailer_size, shape.version, err);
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
    if (!mt_state(e.rng_.raw()))
        return err.fail(NPGPE_EINTERNAL, "the linked GSL's mt19937 is not laid out as libnpgpe "
                        "expects; a checkpoint cannot be loaded");
    if (e.pending_.capacity() != shape.max_pending) {
        PendingSamples table(static_cast<Eigen::Index>(shape.dim), shape.max_pending);
        e.pending_ = std::move(table);
    }
    e.batch_ = shape.batch_size;

    Reader io(in + header_size, len - header_size - trailer_size, shape.version, err);
    Shape again;
    shape_fields(io, again);
    state_fields(io, e);
    if (!io.ok())
        return NPGPE_ECORRUPT;
    if (io.remaining() != 0)
        return err.fail(NPGPE_ECORRUPT, "checkpoint has %zu bytes after its last field", io.remaining());
    return check_state(e, err);
}

// Refuses a well-formed blob whose fields no sequence of calls could have
// produced: every invariant the engine relies on is checked here.
npgpe_status Checkpoint::check_state(const Engine &e, Error &err)
{
    const Options &o = e.opt_;
    const bool newton = o.method == NPGPE_NEWTON;
    const bool searching = e.phase_ == Engine::candidates;
    const bool regression = o.estimator == NPGPE_ESTIMATOR_REGRESSION;
    const std::size_t dim = e.dim(), cap = e.pending_.capacity();
    const auto bad = [&err](const char *what) {
        return err.fail(NPGPE_ECORRUPT, "checkpoint is inconsistent: %s", what);
    };

    // Options and distribution, by the rules of create and the setters.
    {
        Error inner;
        if (Engine::validate(o.method, dim, e.dist_.mu.data(), e.dist_.sigma.data(), e.batch_, inner) ||
            Engine::validate(o.method, dim, e.dist_.mu.data(), e.sigma0_.data(), e.batch_, inner) ||
            e.check_sampling_layout(o.double_sampling, o.antithetic, cap, inner) || !o.consistent(e.batch_, inner))
            return err.fail(NPGPE_ECORRUPT, "checkpoint is inconsistent: %s", inner.text());
    }
    if (e.evaluations_ > (std::size_t(1) << 20) || (!o.adaptive_sampling && e.evaluations_ != 0))
        return bad("adaptive candidate evaluations out of range");
    if (e.ring_.capacity() != o.sample_reuse ||
        (o.sample_reuse && o.sample_reuse < std::max(e.batch_, RegressionEstimator::coefficients(dim))))
        return bad("sample ring smaller than a batch or the fit");
    if (regression && !e.reuse() && e.batch_ < RegressionEstimator::coefficients(dim))
        return bad("a regression batch smaller than the fit without sample reuse");
    if (!(e.noise_.sum_ >= 0.0 && e.noise_.dof_ >= 0.0 && std::isfinite(e.noise_.dof_)) ||
        !(e.noise_.rep_sum_ >= 0.0 && e.noise_.rep_dof_ >= 0.0 && std::isfinite(e.noise_.rep_dof_)) ||
        !(e.candidate_m2_[0] >= 0.0 && e.candidate_m2_[1] >= 0.0) ||
        !(e.floor_factor_.array() >= 0.0).all() || !std::isfinite(e.regr_.rr_) || e.regr_.rr_ < 0.0)
        return bad("noise estimate out of range");
    for (std::size_t k = 0; k < e.ring_.size(); ++k)
        if (!e.ring_.theta(k).allFinite() || !std::isfinite(e.ring_.ret(k)))
            return bad("a reused sample is not finite");
    if (searching && o.step_control == NPGPE_STEP_UNIT)
        return bad("a step-length phase without step-length control");

    // Counters. Samples of the current phase have sequence numbers
    // first_seq, first_seq + 1, ... in the order they were asked.
    const std::size_t phase_size = e.phase_size();
    if (e.asked_ > phase_size || e.told_ > e.asked_)
        return bad("more samples asked than the phase holds, or told than asked");
    if (e.seq_ < 1 || e.seq_ - 1 < e.asked_ ||
        e.seq_ > (std::uint64_t(1) << (64 - PendingSamples::slot_bits)))
        return bad("sequence number out of range");
    if (e.open_pair_ != PendingSamples::none && static_cast<std::size_t>(e.open_pair_) >= cap)
        return bad("open pair slot beyond the table");
    const std::uint64_t first_seq = e.seq_ - e.asked_;

    // Generator: an all-zero mt19937 state only ever yields zeros.
    {
        const Mt19937State *st = mt_state(e.rng_.raw());
        bool zero = (st->mt[0] & 0x80000000ul) == 0;
        for (int i = 1; i < mt_n && zero; ++i)
            zero = st->mt[i] == 0;
        if (zero)
            return bad("degenerate generator state");
    }

    // Pending table: each occupied slot is a sample of this phase, asked once.
    const PendingSamples &p = e.pending_;
    const std::size_t in_use = p.in_use();
    std::vector<std::uint8_t> free_seen(cap, 0);
    for (std::int32_t s : p.free_) {
        if (p.ids_[static_cast<std::size_t>(s)] != 0 || free_seen[static_cast<std::size_t>(s)])
            return bad("free list repeats a slot or lists an occupied one");
        free_seen[static_cast<std::size_t>(s)] = 1;
    }
    const bool pairs = o.antithetic && !searching; // candidates are never mirrored
    std::vector<std::int32_t> by_index; // occupied slots sorted by their place in the phase
    by_index.reserve(in_use);
    std::size_t told_waiting = 0;
    for (std::size_t s = 0; s < cap; ++s) {
        if (p.ids_[s] == 0)
            continue;
        const std::int32_t slot = static_cast<std::int32_t>(s);
        const std::uint64_t id = p.ids_[s], seq = id >> PendingSamples::slot_bits;
        if ((id & (PendingSamples::max_capacity - 1)) != s || seq < first_seq || seq >= e.seq_ ||
            p.index_[s] != seq - first_seq)
            return bad("a pending id does not match its slot or its place in the batch");
        for (Eigen::Index i = 0; i < p.z_.rows(); ++i)
            if (!std::isfinite(p.z_(i, slot)))
                return bad("a pending perturbation is not finite");
        if (p.told_[s]) {
            if (!pairs || !std::isfinite(p.ret_[s]))
                return bad("a told sample still pending outside an antithetic pair, or its return "
                           "is not finite");
            ++told_waiting;
        }
        if (!pairs && p.partner_[s] != PendingSamples::none)
            return bad("a sample has a partner outside antithetic sampling");
        by_index.push_back(slot);
    }
    std::sort(by_index.begin(), by_index.end(),
              [&p](std::int32_t a, std::int32_t b) { return p.index_[a] < p.index_[b]; });
    for (std::size_t k = 1; k < by_index.size(); ++k)
        if (p.index_[by_index[k]] == p.index_[by_index[k - 1]])
            return bad("two pending samples share a place in the batch");
    if (e.told_ != e.asked_ - in_use + told_waiting)
        return bad("told count does not match the pending table");

    // Antithetic pairs (2k, 2k+1): both stay pending until both are told.
    std::size_t pending_pairs = 0, pending_pairs_below_half = 0, pending_below_half = 0;
    const std::size_t units = o.antithetic ? e.batch_ / 2 : e.batch_, half = units / 2;
    for (std::int32_t s : by_index) {
        const std::size_t i = p.index_[s];
        if (!pairs) {
            pending_below_half += i < half;
            continue;
        }
        const std::int32_t mate = p.partner_[s];
        const bool plus = i % 2 == 0;
        if (plus && i + 1 == e.asked_) { // the open pair: its mirror is not asked yet
            if (mate != PendingSamples::none || e.open_pair_ != s)
                return bad("the open antithetic sample is linked or not recorded as open");
            continue;
        }
        if (mate == PendingSamples::none || static_cast<std::size_t>(mate) >= cap ||
            p.ids_[static_cast<std::size_t>(mate)] == 0 || p.partner_[mate] != s ||
            p.index_[mate] != (plus ? i + 1 : i - 1))
            return bad("an antithetic sample's partner is missing or is not its mirror");
        if (plus) {
            if (p.told_[s] && p.told_[mate])
                return bad("a fully told antithetic pair is still pending");
            if (!(p.z_.col(mate) == -p.z_.col(s)))
                return bad("an antithetic pair is not mirrored");
            ++pending_pairs;
            pending_pairs_below_half += i / 2 < half;
        }
    }
    if (pairs && e.asked_ % 2 == 1) {
        const std::int32_t s = e.open_pair_;
        if (s == PendingSamples::none || p.ids_[static_cast<std::size_t>(s)] == 0 ||
            p.index_[s] != e.asked_ - 1)
            return bad("the open antithetic sample is missing");
    }

    // Estimators hold exactly the told units routed to each; a step-length
    // phase holds none.
    std::size_t told_units = 0, told_below_half = 0, regression_n = 0;
    if (!searching && !o.antithetic) {
        told_units = e.asked_ - in_use;
        told_below_half = std::min(e.asked_, half) - pending_below_half;
        regression_n = told_units;
    } else if (!searching) {
        told_units = e.asked_ / 2 - pending_pairs;
        told_below_half = std::min(e.asked_ / 2, half) - pending_pairs_below_half;
        regression_n = 2 * told_units;
    }
    const std::size_t want_grad = (newton && o.double_sampling) ? told_below_half : told_units;
    const std::size_t want_hess = !newton ? 0 : o.double_sampling ? told_units - told_below_half : told_units;
    const auto scale_ok = [](double ref, int exponent, std::size_t n) {
        return std::isfinite(ref) && exponent >= 0 && exponent <= 4096 && (n > 0 || (ref == 0.0 && exponent == 0));
    };
    const auto estimator_ok = [&scale_ok](const auto &est, std::size_t n) {
        if (est.n_ != n || !scale_ok(est.scale_.ref_, est.scale_.exponent_, n + est.n_other_) || !std::isfinite(est.sum_Rww_) ||
            !(est.sum_ww_ >= 0.0) || !std::isfinite(est.sum_ww_) || !est.sum_wR_.allFinite() ||
            !est.sum_w_.allFinite())
            return false;
        return n > 0 || (est.sum_Rww_ == 0.0 && est.sum_ww_ == 0.0 && est.sum_wR_.isZero(0.0) &&
                         est.sum_w_.isZero(0.0));
    };
    if (!estimator_ok(e.grad_, want_grad) || !estimator_ok(e.hess_, want_hess))
        return bad("running sums do not match the returns told");
    // Split baselines: each estimator holds the other half's baseline sums.
    const bool split = newton && o.double_sampling && o.baseline_split;
    const auto variance_ok = [](const auto &est, std::size_t n_other) {
        if (est.n_other_ != n_other || !std::isfinite(est.sum_Rww_other_) || !(est.sum_ww_other_ >= 0.0) ||
            !std::isfinite(est.sum_ww_other_) || !est.sum_w2R_.allFinite() || !est.sum_w2RR_.allFinite() ||
            !est.sum_w2_.allFinite() || (est.sum_w2_.array() < 0.0).any() || (est.sum_w2RR_.array() < 0.0).any())
            return false;
        return n_other > 0 || (est.sum_Rww_other_ == 0.0 && est.sum_ww_other_ == 0.0);
    };
    if (!variance_ok(e.grad_, split ? want_hess : 0) || !variance_ok(e.hess_, split ? want_grad : 0))
        return bad("variance or baseline sums do not match the returns told");
    if (regression) {
        const RegressionEstimator &r = e.regr_;
        // Under reuse the fit is built from the ring at the step (and stays
        // there if the step fails and keeps its batch).
        bool ok = (e.reuse() ? r.n_ <= e.ring_.size() : r.n_ == regression_n) && scale_ok(r.scale_.ref_, r.scale_.exponent_, r.n_) &&
                  r.rhs_.allFinite() && (r.n_ > 0 || r.rhs_.isZero(0.0));
        for (Eigen::Index j = 0; ok && j < r.gram_.cols(); ++j)
            for (Eigen::Index i = 0; ok && i <= j; ++i)
                ok = std::isfinite(r.gram_(i, j)) && (r.n_ > 0 || r.gram_(i, j) == 0.0);
        if (!ok)
            return bad("regression sums do not match the returns told");
    }

    // Step-length control.
    const LineSearch &ls = e.line_search_;
    const TrustRegion &tr = e.trust_region_;
    // Step lengths: t in [0, 2 max_t] for a candidate, [0, max_t] once taken;
    // the trust region tries a fraction in (0, 1].
    const auto in = [](double x, double lo, double hi) { return x >= lo && x <= hi; };
    const double t_hi = 2.0 * LineSearch::max_t;
    if (!std::isfinite(e.slope_) || !std::isfinite(e.predicted_) || !std::isfinite(e.f0_) ||
        !std::isfinite(e.candidate_mean_[0]) || !std::isfinite(e.candidate_mean_[1]))
        return bad("step-length control values not finite");
    // The trust region measures the step with a plain 2-norm, which
    // overflows for |Delta ./ sigma| > ~1e154: a tried fraction of 0 and a
    // length of +inf or NaN (0 * inf) are then reachable, and harmless (the
    // step is rejected and the radius restarts). A zero Newton step makes a
    // zero radius until the phase ends.
    if (!in(e.tried_fraction_, 0.0, 1.0) || !(tr.radius_ >= 0.0) || !in(tr.tried_, 0.0, 1.0) ||
        tr.length_ < 0.0)
        return bad("trust region state out of range");
    if (!std::isfinite(ls.slope_) || !std::isfinite(ls.f0_) || !std::isfinite(ls.best_f_) ||
        !in(ls.t_[0], 0.0, t_hi) || !in(ls.t_[1], 0.0, t_hi) || ls.count_ > 2 ||
        !in(ls.best_t_, 0.0, LineSearch::max_t))
        return bad("line search state out of range");
    if (!in(e.last_t_, 0.0, LineSearch::max_t))
        return bad("last step length out of range");
    // Every candidate mean mu + t direction, t <= 2 max_t, and its
    // perturbation t direction ./ sigma stay finite.
    for (Eigen::Index i = 0; i < e.direction_.size(); ++i)
        if (!(std::fabs(e.direction_[i]) <= 1e300 &&
              std::fabs(e.direction_[i]) <= 1e300 * e.dist_.sigma[i]))
            return bad("search direction out of range");
    if (searching && o.step_control == NPGPE_STEP_LINE_SEARCH && ls.count_ < 1)
        return bad("a line-search phase with no candidate");
    if (!searching && (e.candidate_mean_[0] != 0.0 || e.candidate_mean_[1] != 0.0 ||
                       e.candidate_m2_[0] != 0.0 || e.candidate_m2_[1] != 0.0))
        return bad("candidate returns outside a step-length phase");

    // What the last step used: zero before the first; overflow to +-inf is
    // possible in a reported estimate, NaN is not.
    if ((e.last_gradient_se_.array() < 0.0).any() || has_nan(e.last_gradient_se_) ||
        (e.last_hessian_se_.array() < 0.0).any() || has_nan(e.last_hessian_se_))
        return bad("last step's standard errors negative or NaN");
    if (has_nan(e.last_gradient_) || has_nan(e.last_hessian_) || std::isnan(e.last_b_grad_) ||
        std::isnan(e.last_b_hess_))
        return bad("last step's estimates are NaN");
    if (!newton && (e.last_b_hess_ != 0.0 || e.last_flags_ != 0))
        return bad("a Hessian baseline or step flags on a method without a Hessian");
    // Under step control an estimate precedes its iteration's end, and a
    // search abandoned by npgpe_discard_batch leaves it behind at iteration 0.
    if (e.iteration_ == 0 && !searching && e.opt_.step_control == NPGPE_STEP_UNIT &&
        (!e.last_gradient_.isZero(0.0) || !e.last_hessian_.isZero(0.0) || !e.last_gradient_se_.isZero(0.0) ||
         !e.last_hessian_se_.isZero(0.0) || e.last_b_grad_ != 0.0 ||
         e.last_b_hess_ != 0.0 || e.last_flags_ != 0 || e.last_t_ != 0.0))
        return bad("last step's estimates before any step");

    // Stop criteria and best so far (format version 2).
    const StopCriteria &st = e.stop_;
    if (std::isnan(st.target) || st.target == -INFINITY || !(std::isfinite(st.xtol) && st.xtol >= 0.0))
        return bad("stop settings out of their domain");
    if (std::isnan(st.last_step_) || st.last_step_ < 0.0 || !st.best_theta_.allFinite() ||
        (st.has_best_ ? !std::isfinite(st.best_) || st.evaluations_ == 0 || !e.box_.contains(st.best_theta_.data())
                      : (st.best_ != -INFINITY || st.improved_ || !st.best_theta_.isZero(0.0))))
        return bad("best so far inconsistent");
    return NPGPE_OK;
}

} // namespace libnpgpe
