/* An independent reader of the checkpoint format documented in
 * src/core/checkpoint.hpp, for tests that damage blobs field by field and
 * then recompute the checksum. Offsets are from the start of the blob. */
#ifndef NPGPE_BLOB_LAYOUT_H
#define NPGPE_BLOB_LAYOUT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define BLOB_VERSION 8
#define BLOB_PAYLOAD_LEN 12
#define BLOB_HEADER 20
#define BLOB_MAX_ENTRIES 64

static inline uint64_t get_le(const unsigned char *p, int n)
{
    uint64_t v = 0;
    for (int i = n; i-- > 0;)
        v = (v << 8) | p[i];
    return v;
}
static inline void put_le(unsigned char *p, uint64_t v, int n)
{
    for (int i = 0; i < n; ++i, v >>= 8)
        p[i] = (unsigned char)(v & 0xff);
}
static inline uint32_t get_u32(const unsigned char *p) { return (uint32_t)get_le(p, 4); }
static inline uint64_t get_u64(const unsigned char *p) { return get_le(p, 8); }
static inline void put_u32(unsigned char *p, uint32_t v) { put_le(p, v, 4); }
static inline void put_u64(unsigned char *p, uint64_t v) { put_le(p, v, 8); }
static inline double get_f64(const unsigned char *p)
{
    const uint64_t u = get_u64(p);
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}
static inline void put_f64(unsigned char *p, double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    put_u64(p, u);
}

/* CRC-32 (IEEE 802.3), bit by bit: deliberately not the library's table. */
static inline uint32_t blob_crc32(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

static inline void fix_crc(unsigned char *b, size_t len)
{
    if (len >= 4)
        put_u32(b + len - 4, blob_crc32(b, len - 4));
}

typedef struct {
    uint64_t dim, batch, max_pending, in_use, mt_words;
    size_t method, dim_at, batch_at, max_pending_at;
    size_t step_size, grad_baseline, hess_baseline, double_sampling, antithetic, eigen_floor;
    size_t estimator, step_control, sigma_adaptation, candidate_evaluations;
    size_t mu, sigma, sigma0, asked, told, seq, iteration, open_pair, phase, mt, mti;
    size_t in_use_at, entry[BLOB_MAX_ENTRIES], free_run, free_rest;
    size_t grad_n, hess_n; /* each estimator: n u64, exponent i32, ref, sum_Rww, sum_ww, sum_wR, sum_w */
} blob_layout;

/* Fills L for a well-formed version-1 blob; -1 if it cannot be followed. */
static inline int blob_layout_parse(const unsigned char *b, size_t len, blob_layout *L)
{
    memset(L, 0, sizeof *L);
    if (len < 48)
        return -1;
    L->method = 20;
    L->dim_at = 24;
    L->batch_at = 32;
    L->max_pending_at = 40;
    L->dim = get_u64(b + 24);
    L->batch = get_u64(b + 32);
    L->max_pending = get_u64(b + 40);
    const uint64_t d = L->dim, dh = get_u32(b + 20) == 2 ? d : 0;
    size_t o = 48;
    L->step_size = o, o += 8;
    L->grad_baseline = o++;
    L->hess_baseline = o++;
    L->double_sampling = o++;
    L->antithetic = o++;
    L->eigen_floor = o, o += 8;
    L->estimator = o++;
    L->step_control = o++;
    L->sigma_adaptation = o++;
    L->candidate_evaluations = o, o += 8;
    L->mu = o, o += 8 * d;
    L->sigma = o, o += 8 * d;
    L->sigma0 = o, o += 8 * d;
    L->asked = o, o += 8;
    L->told = o, o += 8;
    L->seq = o, o += 8;
    L->iteration = o, o += 8;
    L->open_pair = o, o += 4;
    L->phase = o, o += 1;
    L->mt = o, o += 624 * 4;
    L->mti = o, o += 4;
    if (o + 8 > len)
        return -1;
    L->in_use_at = o;
    L->in_use = get_u64(b + o), o += 8;
    if (L->in_use > BLOB_MAX_ENTRIES)
        return -1;
    for (uint64_t k = 0; k < L->in_use; ++k) /* slot, id, index, told, ret, partner, z */
        L->entry[k] = o, o += 4 + 8 + 8 + 1 + 8 + 4 + 8 * d;
    if (o + 16 > len)
        return -1;
    L->free_run = o, o += 8;
    L->free_rest = o;
    o += 8 + 4 * get_u64(b + o);
    L->grad_n = o, o += 8 + 4 + 8 * 3 + 16 * d;
    L->hess_n = o, o += 8 + 4 + 8 * 3 + 16 * dh * dh;
    return o <= len ? 0 : -1;
}

#endif
