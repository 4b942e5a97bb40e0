// See alloc_counter.h. The interposers forward to glibc's __libc_* entry
// points, so no dlsym (which itself allocates) is needed.
#include "alloc_counter.h"

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NPGPE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define NPGPE_SANITIZED 1
#endif
#endif

namespace {

volatile int armed = 0;
unsigned long n_alloc = 0, n_free = 0, n_new = 0, n_delete = 0;
long live = 0;
unsigned long fail_countdown = 0;
int fail_happened = 0;

void note_alloc()
{
    if (armed)
        ++n_alloc;
}

void note_free()
{
    if (armed)
        ++n_free;
}

} // namespace

#ifndef NPGPE_SANITIZED

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void __libc_free(void *);
void *__libc_memalign(size_t, size_t);
}

namespace {

// True if this allocation is the one to fail.
bool inject()
{
    if (fail_countdown == 0)
        return false;
    if (--fail_countdown == 0) {
        fail_happened = 1;
        return true;
    }
    return false;
}

void *counted(void *p)
{
    if (p)
        ++live;
    return p;
}

} // namespace

extern "C" {

void *malloc(size_t n)
{
    note_alloc();
    return inject() ? nullptr : counted(__libc_malloc(n));
}

void *calloc(size_t n, size_t m)
{
    note_alloc();
    return inject() ? nullptr : counted(__libc_calloc(n, m));
}

void *realloc(void *p, size_t n)
{
    note_alloc();
    if (inject())
        return nullptr;
    void *q = __libc_realloc(p, n);
    if (!p && q)
        ++live;
    else if (p && !q && n == 0)
        --live;
    return q;
}

void free(void *p)
{
    if (!p)
        return;
    note_free();
    --live;
    __libc_free(p);
}

void *memalign(size_t a, size_t n)
{
    note_alloc();
    return inject() ? nullptr : counted(__libc_memalign(a, n));
}

void *aligned_alloc(size_t a, size_t n) { return memalign(a, n); }

int posix_memalign(void **out, size_t a, size_t n)
{
    void *p = memalign(a, n);
    if (!p)
        return ENOMEM;
    *out = p;
    return 0;
}

void *valloc(size_t n) { return memalign(4096, n); }
void *pvalloc(size_t n) { return memalign(4096, (n + 4095) & ~size_t(4095)); }

} // extern "C"

// operator new/delete: counted apart (they come down to malloc above, which
// counts them as allocations too).
namespace {

void *new_impl(std::size_t n, std::size_t align)
{
    if (armed)
        ++n_new;
    void *p = align > alignof(std::max_align_t) ? memalign(align, n ? n : 1) : malloc(n ? n : 1);
    if (!p)
        throw std::bad_alloc();
    return p;
}

void delete_impl(void *p)
{
    if (p && armed)
        ++n_delete;
    free(p);
}

} // namespace

void *operator new(std::size_t n) { return new_impl(n, 0); }
void *operator new[](std::size_t n) { return new_impl(n, 0); }
void *operator new(std::size_t n, std::align_val_t a) { return new_impl(n, std::size_t(a)); }
void *operator new[](std::size_t n, std::align_val_t a) { return new_impl(n, std::size_t(a)); }
void *operator new(std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return new_impl(n, 0);
    } catch (...) {
        return nullptr;
    }
}
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return new_impl(n, 0);
    } catch (...) {
        return nullptr;
    }
}
void operator delete(void *p) noexcept { delete_impl(p); }
void operator delete[](void *p) noexcept { delete_impl(p); }
void operator delete(void *p, std::size_t) noexcept { delete_impl(p); }
void operator delete[](void *p, std::size_t) noexcept { delete_impl(p); }
void operator delete(void *p, std::align_val_t) noexcept { delete_impl(p); }
void operator delete[](void *p, std::align_val_t) noexcept { delete_impl(p); }
void operator delete(void *p, std::size_t, std::align_val_t) noexcept { delete_impl(p); }
void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { delete_impl(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { delete_impl(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { delete_impl(p); }

extern "C" int alloc_counter_fail_nth(unsigned long n)
{
    fail_countdown = n;
    fail_happened = 0;
    return 1;
}

#else // sanitizer: count through its hooks; no injection

// Declared here: gcc does not install clang's sanitizer/allocator_interface.h,
// though its runtimes export the function.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void *, std::size_t),
                                                         void (*free_hook)(const volatile void *));

namespace {

void malloc_hook(const volatile void *, std::size_t)
{
    note_alloc();
    ++live;
}

void free_hook(const volatile void *p)
{
    if (p) {
        note_free();
        --live;
    }
}

struct InstallHooks {
    InstallHooks() { __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook); }
} install_hooks;

} // namespace

extern "C" int alloc_counter_fail_nth(unsigned long) { return 0; }

#endif

extern "C" {

void alloc_counter_start(void)
{
    n_alloc = n_free = n_new = n_delete = 0;
    live = 0;
    armed = 1;
}

alloc_counts alloc_counter_stop(void)
{
    armed = 0;
    alloc_counts c = {n_alloc, n_free, n_new, n_delete};
    return c;
}

int alloc_counter_works(void)
{
    alloc_counter_start();
    void *volatile p = std::malloc(24);
    std::free(p);
    const alloc_counts c = alloc_counter_stop();
    return c.allocations == 1 && c.frees == 1;
}

int alloc_counter_failed(void) { return fail_happened; }

long alloc_counter_live(void) { return live; }

} // extern "C"
