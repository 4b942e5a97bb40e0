// The ends of a checkpoint's field lists. Every stateful component lists its
// fields once, in `template <class Io> void fields(Io &io)`, as calls such as
// `io.f64("ref", ref_)`; the same list then writes a blob (Writer), counts its
// bytes (Sizer), reads one (Reader, checking the range each type allows) and
// describes the format (Describe, which docs/checkpoint-format.md is made of).
//
// The encoding: every integer little-endian, every double its IEEE-754 bits as
// a u64, every flag one byte 0 or 1, a slot a u32 with 0xffffffff for none.
// (Describe, the fourth end, is in core/checkpoint_describe.hpp.)
// Besides fields, a list has three structures, which Describe prints:
//   repeat(count, n) ... end()   n times what is between them, n a field's value
//   when(condition, c) ... end() what is between them only if c
//   since(version)               the fields of this version onwards
#pragma once

#include <cinttypes>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include <Eigen/Core>

#include "core/error.hpp"
#include "npgpe.h"

namespace libnpgpe {

namespace checkpoint_io {

constexpr std::uint32_t no_slot = 0xffffffffu;     // PendingSamples::none on disk
constexpr std::uint32_t max_slots = 1u << 24;       // PendingSamples::max_capacity

inline std::uint64_t get_le(const unsigned char *p, int bytes) noexcept
{
    std::uint64_t v = 0;
    for (int i = bytes; i-- > 0;)
        v = (v << 8) | p[i];
    return v;
}

inline void put_le(unsigned char *p, std::uint64_t v, int bytes) noexcept
{
    for (int i = 0; i < bytes; ++i, v >>= 8)
        p[i] = static_cast<unsigned char>(v & 0xffu);
}

// The dotted name of the field being read or described ("pending.z"), made
// of the scopes open and the field's own name, in a fixed buffer.
class Path {
public:
    void push(const char *scope) noexcept
    {
        depth_[levels_++] = len_;
        append(scope);
        append(".");
    }
    void pop() noexcept { len_ = depth_[--levels_], text_[len_] = '\0'; }
    const char *of(const char *name) noexcept
    {
        const std::size_t keep = len_;
        append(name);
        std::memcpy(field_, text_, len_ + 1);
        len_ = keep, text_[len_] = '\0';
        return field_;
    }

private:
    void append(const char *s) noexcept
    {
        for (; *s && len_ + 1 < sizeof text_; ++s)
            text_[len_++] = *s;
        text_[len_] = '\0';
    }
    char text_[96] = "", field_[96] = "";
    std::size_t len_ = 0, depth_[8] = {}, levels_ = 0;
};

// The calls every end shares, each in terms of one primitive per end:
// value(name, v, bytes) for integers, f64(name, x) for doubles.
template <class Self>
class Fields {
public:
    void push(const char *scope) noexcept { path_.push(scope); }
    void pop() noexcept { path_.pop(); }

    // Fields without a name of their own take the next of `names` (a block
    // whose order is fixed by a table elsewhere).
    void names(const char *const *list, std::size_t n) noexcept { queue_ = list, queued_ = n; }

protected:
    const char *next_name() noexcept { return queued_ ? (--queued_, *queue_++) : "?"; }
    Self &self() noexcept { return static_cast<Self &>(*this); }
    Path path_;

private:
    const char *const *queue_ = nullptr;
    std::size_t queued_ = 0;
};

// RAII for a named group of fields: `Scope<Io> s(io, "pending");`
template <class Io>
class Scope {
public:
    Scope(Io &io, const char *name) noexcept : io_(io) { io_.push(name); }
    ~Scope() { io_.pop(); }
    Scope(const Scope &) = delete;
    Scope &operator=(const Scope &) = delete;

private:
    Io &io_;
};

// ---- Writer and Sizer --------------------------------------------------------

template <bool Counting>
class Out : public Fields<Out<Counting>> {
public:
    static constexpr bool reading = false, describing = false;
    Out(unsigned char *p, std::uint32_t version) noexcept : p_(p), version_(version) {}
    std::uint32_t version() const noexcept { return version_; }
    bool since(std::uint32_t v) const noexcept { return version_ >= v; }
    std::size_t written() const noexcept { return n_; }
    bool ok() const noexcept { return true; }

    void u8(const char *, unsigned char v) noexcept { put(v, 1); }
    void u32(const char *, std::uint32_t v) noexcept { put(v, 4); }
    void u64(const char *, std::uint64_t v) noexcept { put(v, 8); }
    void count(const char *, std::size_t v) noexcept { put(v, 8); }
    void i32(const char *, int v) noexcept { put(static_cast<std::uint32_t>(v), 4); }
    void flag(const char *, bool v) noexcept { put(v ? 1 : 0, 1); }
    void byte_flag(const char *, unsigned char v) noexcept { put(v ? 1 : 0, 1); }
    void method(const char *, npgpe_method m) noexcept { put(static_cast<std::uint32_t>(m), 4); }
    void baseline(const char *, npgpe_baseline b) noexcept { put(static_cast<std::uint32_t>(b), 1); }
    template <class T>
    void small_enum(const char *, T v, unsigned) noexcept { put(static_cast<std::uint64_t>(v), 1); }
    void slot(const char *, std::int32_t s) noexcept { put(s < 0 ? no_slot : static_cast<std::uint32_t>(s), 4); }
    void f64(const char *, double x) noexcept
    {
        std::uint64_t u;
        std::memcpy(&u, &x, sizeof u);
        put(u, 8);
    }
    void u32s(const char *name, const std::uint32_t *w, int n) noexcept
    {
        for (int i = 0; i < n; ++i)
            u32(name, w[i]);
    }
    template <class Dense>
    void f64s(const char *name, const Dense &a, const char *) noexcept
    {
        for (Eigen::Index i = 0; i < a.size(); ++i)
            f64(name, a.data()[i]);
    }
    template <class Matrix>
    void f64_upper(const char *name, const Matrix &m, const char *) noexcept
    {
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            for (Eigen::Index i = 0; i <= j; ++i)
                f64(name, m(i, j));
    }
    std::uint64_t repeat(const char *, std::uint64_t n) noexcept { return n; }
    bool when(const char *, bool c) noexcept { return c; }
    void end() noexcept {}

    // The unnamed forms (see Fields::names).
    void f64(double x) noexcept { f64("", x); }
    void baseline(npgpe_baseline b) noexcept { baseline("", b); }
    void flag(bool v) noexcept { flag("", v); }
    void count(std::size_t v) noexcept { count("", v); }
    template <class T>
    void small_enum(T v, unsigned max) noexcept { small_enum("", v, max); }

private:
    void put(std::uint64_t v, int bytes) noexcept
    {
        if (!Counting)
            put_le(p_ + n_, v, bytes);
        n_ += static_cast<std::size_t>(bytes);
    }
    unsigned char *p_;
    std::uint32_t version_;
    std::size_t n_ = 0;
};
using Writer = Out<false>;
using Sizer = Out<true>;

// ---- Reader ------------------------------------------------------------------

class Reader : public Fields<Reader> {
public:
    static constexpr bool reading = true, describing = false;
    // `offset`: where p is in the blob, for messages.
    Reader(const unsigned char *p, std::size_t n, std::size_t offset, std::uint32_t version, Error &err) noexcept
        : p_(p), n_(n), offset_(offset), version_(version), err_(err)
    {
    }
    std::uint32_t version() const noexcept { return version_; }
    bool since(std::uint32_t v) const noexcept { return version_ >= v; }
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

    void u8(const char *name, unsigned char &v) noexcept { v = static_cast<unsigned char>(get(name, 1)); }
    void u32(const char *name, std::uint32_t &v) noexcept { v = static_cast<std::uint32_t>(get(name, 4)); }
    void u64(const char *name, std::uint64_t &v) noexcept { v = get(name, 8); }
    void count(const char *name, std::size_t &v) noexcept
    {
        const std::uint64_t u = get(name, 8);
        if (u > std::numeric_limits<std::size_t>::max())
            fail("checkpoint holds a count of %" PRIu64 ", too large for this platform", u);
        v = static_cast<std::size_t>(u);
    }
    void i32(const char *name, int &v) noexcept
    {
        const std::uint32_t u = static_cast<std::uint32_t>(get(name, 4));
        v = u > 0x7fffffffu ? -static_cast<int>(~u) - 1 : static_cast<int>(u);
    }
    void flag(const char *name, bool &v) noexcept { v = boolean(name); }
    void byte_flag(const char *name, unsigned char &v) noexcept { v = boolean(name) ? 1 : 0; }
    void method(const char *name, npgpe_method &m) noexcept
    {
        const std::uint64_t u = get(name, 4);
        if (u > NPGPE_NEWTON)
            fail("checkpoint holds an unknown method %" PRIu64, u);
        m = static_cast<npgpe_method>(u <= NPGPE_NEWTON ? u : 0);
    }
    void baseline(const char *name, npgpe_baseline &b) noexcept
    {
        const std::uint64_t u = get(name, 1);
        if (u > NPGPE_BASELINE_OPTIMAL)
            fail("checkpoint holds an unknown baseline %" PRIu64, u);
        b = static_cast<npgpe_baseline>(u <= NPGPE_BASELINE_OPTIMAL ? u : 0);
    }
    // An enumeration stored in one byte, valid from 0 to max.
    template <class T>
    void small_enum(const char *name, T &v, unsigned max) noexcept
    {
        const std::uint64_t u = get(name, 1);
        if (u > max)
            fail("checkpoint holds %" PRIu64 " for a setting whose values end at %u", u, max);
        v = static_cast<T>(u <= max ? u : 0);
    }
    void slot(const char *name, std::int32_t &s) noexcept
    {
        const std::uint64_t u = get(name, 4);
        if (u != no_slot && u >= max_slots)
            fail("checkpoint holds a slot %" PRIu64 " beyond the largest table", u);
        s = (u == no_slot || u >= max_slots) ? -1 : static_cast<std::int32_t>(u);
    }
    void f64(const char *name, double &x) noexcept
    {
        const std::uint64_t u = get(name, 8);
        std::memcpy(&x, &u, sizeof x);
    }
    void u32s(const char *name, std::uint32_t *w, int n) noexcept
    {
        for (int i = 0; i < n; ++i)
            u32(name, w[i]);
    }
    template <class Dense>
    void f64s(const char *name, Dense &&a, const char *) noexcept
    {
        for (Eigen::Index i = 0; i < a.size(); ++i)
            f64(name, a.data()[i]);
    }
    template <class Matrix>
    void f64_upper(const char *name, Matrix &m, const char *) noexcept
    {
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            for (Eigen::Index i = 0; i <= j; ++i)
                f64(name, m(i, j));
    }
    std::uint64_t repeat(const char *, std::uint64_t n) noexcept { return ok_ ? n : 0; }
    bool when(const char *, bool c) noexcept { return c && ok_; }
    void end() noexcept {}

    // The unnamed forms (see Fields::names).
    void f64(double &x) noexcept { f64(next_name(), x); }
    void baseline(npgpe_baseline &b) noexcept { baseline(next_name(), b); }
    void flag(bool &v) noexcept { flag(next_name(), v); }
    void count(std::size_t &v) noexcept { count(next_name(), v); }
    template <class T>
    void small_enum(T &v, unsigned max) noexcept { small_enum(next_name(), v, max); }

private:
    std::uint64_t get(const char *name, int bytes) noexcept
    {
        if (!ok_)
            return 0;
        if (remaining() < static_cast<std::size_t>(bytes)) {
            fail("checkpoint is truncated: field %s at byte %zu runs past the payload", path_.of(name),
                 pos_ + offset_);
            return 0;
        }
        const std::uint64_t v = get_le(p_ + pos_, bytes);
        pos_ += static_cast<std::size_t>(bytes);
        return v;
    }
    bool boolean(const char *name) noexcept
    {
        const std::uint64_t u = get(name, 1);
        if (u > 1)
            fail("checkpoint holds a flag of value %" PRIu64 " in %s", u, path_.of(name));
        return u == 1;
    }

    const unsigned char *p_;
    std::size_t n_, pos_ = 0, offset_;
    std::uint32_t version_;
    Error &err_;
    bool ok_ = true;
};

} // namespace checkpoint_io

} // namespace libnpgpe
