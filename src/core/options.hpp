// The settings of an optimizer handle, generated from the table of
// core/options.def: the fields, their defaults and ranges, their checkpoint
// fields and the checks a loaded checkpoint must pass.
#pragma once

#include <cfloat>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "npgpe.h"
#include "core/error.hpp"

namespace libnpgpe {

enum class OptionKind { REAL, FLAG, COUNT, BASELINE, ENUM };
// Where a checkpoint stores an option (core/options.def).
enum class OptionBlob { SHAPE, HEAD, SAFEGUARD, REUSE, TAIL };

constexpr unsigned method_bit(npgpe_method m) noexcept { return 1u << static_cast<unsigned>(m); }
constexpr unsigned ALL_METHODS = 7u, NEWTON_ONLY = 4u, NOT_NEWTON = 3u;

// The field of an option the engine keeps elsewhere (max_pending: the
// capacity of its pending table).
struct Absent {};

// One row of core/options.def.
struct OptionRow {
    npgpe_option id;
    const char *name, *noun;
    OptionKind kind;
    double lower, upper; // closed
    unsigned methods;    // method_bit()s
    bool while_sampling;
    OptionBlob blob;
    std::uint32_t since;

    bool applies(npgpe_method m) const noexcept { return (methods & method_bit(m)) != 0; }
    // In [lower, upper], and integral for the integer kinds (NaN never is).
    bool admits(double v) const noexcept;
};

// The row of option number `o`, nullptr for a number without one.
const OptionRow *option_row(long o) noexcept;
// The value option `o` has on a new handle of method m and batch size `batch`.
double option_default(npgpe_option o, npgpe_method m, std::size_t batch) noexcept;

struct Options {
    npgpe_method method = NPGPE_NEWTON;
#define NPGPE_OPTION(ID, num, name, kind, type, ...) type name{};
#include "core/options.def"
#undef NPGPE_OPTION

    Options() noexcept : Options(NPGPE_NEWTON, 0) {}
    Options(npgpe_method m, std::size_t batch) noexcept;

    // The value of an option with a field, as a double (true: 1).
    double get(npgpe_option o) const noexcept;
    // Stores a value row.admits(): nothing more is checked.
    void store(npgpe_option o, double v) noexcept;
    // Whether every field lies in its range and every option that does not
    // apply to the method has its default; if not, why in `why`.
    bool consistent(std::size_t batch, Error &why) const noexcept;
};

namespace option_detail {

template <OptionKind K, class Io, class T>
void field(Io &io, const char *name, T &x, double upper)
{
    if constexpr (std::is_same_v<std::remove_const_t<T>, Absent>) {
        (void)io, (void)name, (void)x, (void)upper;
    } else if constexpr (K == OptionKind::REAL) {
        io.f64(name, x);
    } else if constexpr (K == OptionKind::FLAG) {
        io.flag(name, x);
    } else if constexpr (K == OptionKind::COUNT) {
        io.count(name, x);
    } else if constexpr (K == OptionKind::BASELINE) {
        io.baseline(name, x);
    } else {
        io.small_enum(name, x, static_cast<unsigned>(upper));
    }
}

// A value row.admits() as the field's type.
template <class T>
T from_double(double v) noexcept
{
    if constexpr (std::is_same_v<T, bool>)
        return v != 0.0;
    else if constexpr (std::is_enum_v<T>)
        return static_cast<T>(static_cast<long>(v));
    else
        return static_cast<T>(v);
}

template <class T>
void set_legacy(T &x, double v) noexcept
{
    if constexpr (!std::is_same_v<T, Absent> && !std::is_const_v<T>)
        x = from_double<T>(v);
}

} // namespace option_detail

// The checkpoint fields of the options stored at `place`, in the order of
// their rows; an option newer than the blob being read takes its legacy
// value (its default on a method it does not apply to). Each field is named
// "options.<name>"; `Io` is one of the ends of core/checkpoint_io.hpp.
template <class Io, class O>
void options_fields(Io &io, O &o, OptionBlob place)
{
#define NPGPE_OPTION(ID, num, name, kind, type, def, lo, hi, methods, while_sampling, blob, since, legacy, noun) \
    if (place == OptionBlob::blob) {                                                                          \
        if (io.version() >= since)                                                                            \
            option_detail::field<OptionKind::kind>(io, "options." #name, o.name, hi);                         \
        else if constexpr (Io::reading)                                                                       \
            option_detail::set_legacy(o.name, (methods & method_bit(o.method))                                \
                                                  ? double(legacy)                                            \
                                                  : option_default(NPGPE_OPTION_##ID, o.method, 0));          \
    }
#include "core/options.def"
#undef NPGPE_OPTION
}

} // namespace libnpgpe
