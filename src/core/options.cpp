#include "core/options.hpp"

#include <cmath>

namespace libnpgpe {

#define NPGPE_OPTION(ID, num, ...) \
    static_assert(NPGPE_OPTION_##ID == num, "npgpe.h numbers NPGPE_OPTION_" #ID " as core/options.def does");
#include "core/options.def"
#undef NPGPE_OPTION

namespace {

constexpr OptionRow rows[] = {
#define NPGPE_OPTION(ID, num, name, kind, type, def, lo, hi, methods, while_sampling, blob, since, legacy, noun) \
    {NPGPE_OPTION_##ID, #name, noun, OptionKind::kind, double(lo), double(hi), methods, while_sampling != 0,    \
     OptionBlob::blob, since},
#include "core/options.def"
#undef NPGPE_OPTION
};
constexpr long row_count = static_cast<long>(sizeof rows / sizeof *rows);

// Rows are numbered 0, 1, ... in order, so that a number indexes its row.
constexpr bool numbered_in_order() noexcept
{
    for (long i = 0; i < row_count; ++i)
        if (static_cast<long>(rows[i].id) != i)
            return false;
    return true;
}
static_assert(numbered_in_order(), "core/options.def numbers its rows 0, 1, ... in order");

template <class T>
double to_double(const T &x) noexcept
{
    if constexpr (std::is_same_v<T, bool>)
        return x ? 1.0 : 0.0;
    else
        return static_cast<double>(x);
}
double to_double(const Absent &) noexcept { return 0.0; }

} // namespace

bool OptionRow::admits(double v) const noexcept
{
    if (!(v >= lower && v <= upper))
        return false;
    return kind == OptionKind::REAL || v == std::floor(v);
}

const OptionRow *option_row(long o) noexcept
{
    return o >= 0 && o < row_count ? &rows[o] : nullptr;
}

double option_default(npgpe_option o, npgpe_method m, std::size_t b) noexcept
{
    (void)m, (void)b;
    switch (o) {
#define NPGPE_OPTION(ID, num, name, kind, type, def, ...) \
    case NPGPE_OPTION_##ID:                               \
        return to_double(def);
#include "core/options.def"
#undef NPGPE_OPTION
    }
    return 0.0;
}

Options::Options(npgpe_method m, std::size_t batch) noexcept : method(m)
{
#define NPGPE_OPTION(ID, num, name, kind, type, ...) \
    option_detail::set_legacy(name, option_default(NPGPE_OPTION_##ID, m, batch));
#include "core/options.def"
#undef NPGPE_OPTION
}

double Options::get(npgpe_option o) const noexcept
{
    switch (o) {
#define NPGPE_OPTION(ID, num, name, kind, type, ...) \
    case NPGPE_OPTION_##ID:                          \
        return to_double(name);
#include "core/options.def"
#undef NPGPE_OPTION
    }
    return 0.0;
}

void Options::store(npgpe_option o, double v) noexcept
{
    switch (o) {
#define NPGPE_OPTION(ID, num, name, kind, type, ...) \
    case NPGPE_OPTION_##ID:                          \
        option_detail::set_legacy(name, v);          \
        return;
#include "core/options.def"
#undef NPGPE_OPTION
    }
}

bool Options::consistent(std::size_t batch, Error &why) const noexcept
{
    for (const OptionRow &row : rows) {
        if (row.blob == OptionBlob::SHAPE)
            continue; // checked with the shape
        const double v = get(row.id);
        if (!row.admits(v)) {
            why.fail(NPGPE_ECORRUPT, "%s (%g) is outside [%g, %g]", row.noun, v, row.lower, row.upper);
            return false;
        }
        if (!row.applies(method) && v != option_default(row.id, method, batch)) {
            why.fail(NPGPE_ECORRUPT, "%s changed on a method it does not apply to", row.noun);
            return false;
        }
    }
    return true;
}

} // namespace libnpgpe
