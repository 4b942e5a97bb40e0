/* The envelope of a checkpoint blob (docs/checkpoint-format.md): its byte
 * order and checksum, written independently of the library's, for tests that
 * damage blobs and then recompute the checksum. Offsets are from the start of
 * the blob; the fields of the payload are found with blob_format.h, which
 * reads them from the document. */
#ifndef NPGPE_BLOB_LAYOUT_H
#define NPGPE_BLOB_LAYOUT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define BLOB_VERSION 8
#define BLOB_PAYLOAD_LEN 12
#define BLOB_HEADER 20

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

#endif
