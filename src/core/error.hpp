// (The C++ namespace is libnpgpe: `npgpe` is the C handle type.)
// A fixed-size error message owned by a handle: failures in the ask/tell loop
// report through it without allocating.
#pragma once

#include <cstdarg>
#include <cstdio>

#include "npgpe.h"

namespace libnpgpe {

class Error {
public:
    void clear() noexcept { text_[0] = '\0'; }
    const char *text() const noexcept { return text_; }

    // Records a formatted message and returns `s`, so a failure reads
    // `return err.fail(NPGPE_EINVAL, "sigma[%zu] = %g is not positive", i, s);`
    npgpe_status fail(npgpe_status s, const char *fmt, ...) noexcept
        __attribute__((format(printf, 3, 4)))
    {
        va_list ap;
        va_start(ap, fmt);
        std::vsnprintf(text_, sizeof text_, fmt, ap);
        va_end(ap);
        return s;
    }

private:
    char text_[256] = "";
};

} // namespace libnpgpe
