// The fourth end of the checkpoint's field lists (core/checkpoint_io.hpp):
// prints each field's dotted name and type, one per line, and the structures
// around them, instead of its bytes, which is what docs/checkpoint-format.md
// lists; and checks the extent each array names ("dim", "dh*dh") against its
// size. Allocates; used by Checkpoint::describe only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/checkpoint_io.hpp"

namespace libnpgpe {

namespace checkpoint_io {

class Describe : public Fields<Describe> {
public:
    static constexpr bool reading = false, describing = true;
    struct Symbol {
        const char *name;
        std::uint64_t value;
    };

    // Prints to `out`, or with out == nullptr only checks the extents.
    Describe(std::uint32_t version, const Symbol *symbols, std::size_t n, std::string *out)
        : version_(version), symbols_(symbols), n_symbols_(n), out_(out)
    {
    }
    std::uint32_t version() const noexcept { return version_; }
    bool since(std::uint32_t v) const noexcept { return version_ >= v; }
    bool ok() const noexcept { return error_.empty(); }
    const std::string &error() const noexcept { return error_; }

    void u8(const char *name, unsigned char) { line(name, "u8"); }
    void u32(const char *name, std::uint32_t) { line(name, "u32"); }
    void u64(const char *name, std::uint64_t) { line(name, "u64"); }
    void count(const char *name, std::size_t) { line(name, "u64"); }
    void i32(const char *name, int) { line(name, "i32"); }
    void flag(const char *name, bool) { line(name, "bool8"); }
    void byte_flag(const char *name, unsigned char) { line(name, "bool8"); }
    void method(const char *name, npgpe_method) { line(name, "enum32(0..2)"); }
    void baseline(const char *name, npgpe_baseline) { line(name, "enum8(0..1)"); }
    template <class T>
    void small_enum(const char *name, T, unsigned max)
    {
        line(name, ("enum8(0.." + std::to_string(max) + ")").c_str());
    }
    void slot(const char *name, std::int32_t) { line(name, "slot32"); }
    void f64(const char *name, double) { line(name, "f64"); }
    void u32s(const char *name, const std::uint32_t *, int n)
    {
        line(name, ("u32[" + std::to_string(n) + "]").c_str());
    }
    template <class Dense>
    void f64s(const char *name, const Dense &a, const char *extent)
    {
        array(name, static_cast<std::uint64_t>(a.size()), extent);
    }
    template <class Matrix>
    void f64_upper(const char *name, const Matrix &m, const char *extent)
    {
        const std::uint64_t n = static_cast<std::uint64_t>(m.cols());
        array(name, n * (n + 1) / 2, extent);
    }
    // A listing shows one pass of a repeated block: the reference engine
    // must have one to show.
    std::uint64_t repeat(const char *count, std::uint64_t n)
    {
        open("for each of ", count, n > 0);
        return n > 0 ? 1 : 0;
    }
    bool when(const char *condition, bool c)
    {
        open("if ", condition, c);
        return c;
    }
    void end()
    {
        --depth_;
        emit("end");
    }

    void f64(double) { f64(next_name(), 0.0); }
    void baseline(npgpe_baseline b) { baseline(next_name(), b); }
    void flag(bool v) { flag(next_name(), v); }
    void count(std::size_t v) { count(next_name(), v); }
    template <class T>
    void small_enum(T v, unsigned max) { small_enum(next_name(), v, max); }

private:
    void emit(const std::string &text)
    {
        if (out_)
            *out_ += std::string(2 * static_cast<std::size_t>(depth_), ' ') + text + "\n";
    }
    void line(const char *name, const char *type)
    {
        if (std::strcmp(name, "?") == 0)
            note("a field has no name");
        std::string text = path_.of(name);
        text.resize(std::max<std::size_t>(text.size() + 1, 36 - 2 * static_cast<std::size_t>(depth_)), ' ');
        emit(text + type);
    }
    void open(const char *word, const char *what, bool present)
    {
        if (out_ && !present)
            note(std::string("the reference engine has no ") + path_.of(what));
        emit(std::string(word) + path_.of(what) + ":");
        ++depth_;
    }
    void array(const char *name, std::uint64_t size, const char *extent)
    {
        if (value(extent) != size)
            note(std::string(path_.of(name)) + " holds " + std::to_string(size) + " doubles, not " + extent);
        line(name, (std::string("f64[") + extent + "]").c_str());
    }
    // A product of symbols and numbers, "dh*dh".
    std::uint64_t value(const char *extent)
    {
        std::uint64_t v = 1;
        for (const char *p = extent; *p;) {
            const char *q = std::strchr(p, '*');
            const std::string token(p, q ? static_cast<std::size_t>(q - p) : std::strlen(p));
            std::uint64_t t = 0;
            bool known = std::strspn(token.c_str(), "0123456789") == token.size() && !token.empty();
            if (known)
                t = std::strtoull(token.c_str(), nullptr, 10);
            for (std::size_t i = 0; i < n_symbols_ && !known; ++i)
                if (token == symbols_[i].name)
                    t = symbols_[i].value, known = true;
            if (!known)
                note("unknown extent " + token);
            v *= t;
            p = q ? q + 1 : p + token.size();
        }
        return v;
    }
    void note(const std::string &what)
    {
        if (error_.empty())
            error_ = what;
    }

    std::uint32_t version_;
    const Symbol *symbols_;
    std::size_t n_symbols_;
    std::string *out_;
    std::string error_;
    int depth_ = 0;
};

} // namespace checkpoint_io

} // namespace libnpgpe
