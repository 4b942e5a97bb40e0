/* libFuzzer target: arbitrary bytes to npgpe_load. With the first byte odd
 * the rest is taken as a blob whose payload length and checksum are made
 * valid first, so that the reader and the consistency checks behind the
 * checksum are fuzzed too. Traps unless the load is NPGPE_ECORRUPT with a
 * message and no handle, or a handle that runs a phase and saves to a blob
 * that loads into itself. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

#include "../reliability/blob_layout.h"

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond))                                                                               \
            __builtin_trap();                                                                      \
    } while (0)

static unsigned char blob[1 << 17], again[1 << 17], third[1 << 17];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size - 1 > sizeof blob)
        return 0;
    const int fixup = data[0] & 1;
    const size_t len = size - 1;
    memcpy(blob, data + 1, len);
    if (fixup && len >= BLOB_HEADER + 4) {
        put_u64(blob + BLOB_PAYLOAD_LEN, len - BLOB_HEADER - 4);
        fix_crc(blob, len);
    }
    /* The pending table is as large as the saved handle's: a blob that claims
     * a huge one makes a legitimate huge allocation. Keep the fuzzer's within
     * its memory limit. */
    if (len >= 48) {
        const uint64_t dim = get_u64(blob + 24), cap = get_u64(blob + 40);
        if (dim <= 4096 && cap <= (1u << 24) && (dim + 5) * cap > (1u << 22))
            return 0;
    }
    npgpe *h = (npgpe *)blob;
    const npgpe_status st = npgpe_load(&h, blob, len);
    char msg[256] = "";
    const npgpe_status checked = npgpe_validate_checkpoint(blob, len, msg, sizeof msg);
    CHECK(checked == st);
    if (st != NPGPE_OK) {
        CHECK(st == NPGPE_ECORRUPT || st == NPGPE_ENOMEM);
        CHECK(h == NULL);
        CHECK(msg[0] != '\0');
        return 0;
    }
    CHECK(h != NULL && msg[0] == '\0');

    /* Whatever was accepted is a state the engine can be in: it runs. */
    const size_t dim = npgpe_dim(h);
    double *theta = malloc(dim * sizeof(double));
    CHECK(theta != NULL);
    for (int asks = 0; asks < 64 && npgpe_asks_left(h) > 0; ++asks) {
        uint64_t id;
        if (npgpe_sample(h, theta, &id) != NPGPE_OK)
            break;
        for (size_t i = 0; i < dim; ++i)
            CHECK(isfinite(theta[i]));
        CHECK(npgpe_report_return(h, id, theta[0]) == NPGPE_OK);
    }
    const npgpe_status s = npgpe_step(h);
    CHECK(s == NPGPE_OK || s == NPGPE_ESTATE || s == NPGPE_ENUMERIC);
    free(theta);

    size_t n = 0, n2 = 0, n3 = 0;
    CHECK(npgpe_save(h, NULL, 0, &n) == NPGPE_OK);
    if (n <= sizeof again) {
        CHECK(npgpe_save(h, again, sizeof again, &n2) == NPGPE_OK && n2 == n);
        npgpe *g = NULL;
        CHECK(npgpe_load(&g, again, n) == NPGPE_OK);
        CHECK(npgpe_save(g, third, sizeof third, &n3) == NPGPE_OK);
        CHECK(n3 == n && memcmp(again, third, n) == 0);
        npgpe_destroy(g);
    }
    npgpe_destroy(h);
    return 0;
}
