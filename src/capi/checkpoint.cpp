// The C API of checkpoints: argument checks, exception translation and calls
// into core/checkpoint. The format lives there.
#include "npgpe.h"

#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

#include "capi/guard.hpp"
#include "capi/handle.hpp"
#include "core/checkpoint.hpp"

namespace {

// Builds a handle from a blob; on failure *out stays NULL and err says why.
npgpe_status load(npgpe **out, const void *buf, size_t len, libnpgpe::Error &err) noexcept
{
    try {
        std::unique_ptr<npgpe> h;
        const npgpe_status s = libnpgpe::Checkpoint::load(
            static_cast<const unsigned char *>(buf), len,
            [&h](auto... args) -> libnpgpe::Engine & {
                h.reset(new npgpe(args...));
                return h->engine;
            },
            err);
        if (s == NPGPE_OK)
            *out = h.release();
        return s; // otherwise h, whatever it holds, is destroyed here
    } catch (const std::bad_alloc &) {
        return err.fail(NPGPE_ENOMEM, "out of memory while loading a checkpoint");
    } catch (...) {
        return err.fail(NPGPE_EINTERNAL, "internal error while loading a checkpoint");
    }
}

} // namespace

extern "C" {

npgpe_status npgpe_save(const npgpe *h, void *buf, size_t cap, size_t *needed)
{
    if (!h)
        return NPGPE_EINVAL;
    return libnpgpe::guarded(h->err, [&] {
        const size_t size = libnpgpe::Checkpoint::size(h->engine);
        if (needed)
            *needed = size;
        if (!buf) {
            if (!needed)
                return h->err.fail(NPGPE_EINVAL, "buf and needed are both NULL");
            return NPGPE_OK;
        }
        if (cap < size)
            return h->err.fail(NPGPE_EINVAL, "buffer of %zu bytes is too small: the checkpoint "
                               "needs %zu", cap, size);
        if (npgpe_status s = h->engine.check_configuration(h->err)) // a blob npgpe_load would refuse
            return s;
        return libnpgpe::Checkpoint::save(h->engine, static_cast<unsigned char *>(buf), h->err);
    });
}

npgpe_status npgpe_load(npgpe **out, const void *buf, size_t len)
{
    if (!out)
        return NPGPE_EINVAL;
    *out = nullptr;
    if (!buf)
        return NPGPE_EINVAL;
    libnpgpe::Error scratch;
    return load(out, buf, len, scratch);
}

npgpe_status npgpe_validate_checkpoint(const void *buf, size_t len, char *msg, size_t msg_cap)
{
    libnpgpe::Error err;
    npgpe_status s;
    if (!buf) {
        s = err.fail(NPGPE_EINVAL, "buf is NULL");
    } else {
        npgpe *h = nullptr;
        s = load(&h, buf, len, err);
        npgpe_destroy(h);
    }
    if (msg && msg_cap > 0)
        std::snprintf(msg, msg_cap, "%s", err.text());
    return s;
}

} // extern "C"
