/* A reader of checkpoint blobs that knows nothing of the format but what
 * docs/checkpoint-format.md says: it walks the field listing of the blob's
 * version over the blob and records where each field is, for tests that damage
 * blobs field by field. NPGPE_FORMAT_DOC is the document's path. */
#ifndef NPGPE_BLOB_FORMAT_H
#define NPGPE_BLOB_FORMAT_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "blob_layout.h"

typedef struct {
    char name[48];
    size_t at, size; /* offset in the blob, bytes */
    uint64_t value;  /* an integer field's value */
} blob_field;

typedef struct {
    blob_field *f;
    size_t n, cap;
    size_t end; /* where the walk stopped */
} blob_format;

typedef struct {
    int kind; /* 0 field, 1 for each of, 2 if, 3 end */
    char name[48], type[32];
    int has_value;
    uint64_t value; /* if name == value */
} blob_line;

/* The document's listing of `version`, parsed; the count of lines, or -1. */
static int blob_format_listing(uint32_t version, blob_line *lines, int max)
{
    FILE *f = fopen(NPGPE_FORMAT_DOC, "rb");
    if (!f)
        return -1;
    char marker[64], row[256];
    snprintf(marker, sizeof marker, "<!-- listing: version %u -->", (unsigned)version);
    int state = 0, n = 0; /* 0 before the marker, 1 before the fence, 2 inside */
    while (fgets(row, sizeof row, f) && state < 3) {
        row[strcspn(row, "\n")] = '\0';
        if (state == 0 && strcmp(row, marker) == 0)
            state = 1;
        else if (state == 1 && strncmp(row, "```", 3) == 0)
            state = 2;
        else if (state == 2 && strncmp(row, "```", 3) == 0)
            state = 3;
        else if (state == 2 && n < max) {
            blob_line *L = &lines[n++];
            memset(L, 0, sizeof *L);
            const char *s = row + strspn(row, " ");
            char a[64] = "", b[64] = "", c[64] = "";
            if (strncmp(s, "for each of ", 12) == 0) {
                L->kind = 1;
                sscanf(s + 12, "%47[^:]", L->name);
            } else if (strncmp(s, "if ", 3) == 0) {
                L->kind = 2;
                const int k = sscanf(s + 3, "%63s %63s %63[^:]", a, b, c);
                a[strcspn(a, ":")] = '\0';
                snprintf(L->name, sizeof L->name, "%s", a);
                L->has_value = k == 3 && strcmp(b, "==") == 0;
                L->value = L->has_value ? strtoull(c, NULL, 10) : 0;
            } else if (strcmp(s, "end") == 0) {
                L->kind = 3;
            } else if (sscanf(s, "%47s %31s", L->name, L->type) != 2) {
                n = -1;
                break;
            }
        }
    }
    fclose(f);
    return state == 3 ? n : -1;
}

/* The value of the last field called `name`, 0 if there is none. */
static uint64_t blob_value(const blob_format *B, const char *name)
{
    for (size_t i = B->n; i-- > 0;)
        if (strcmp(B->f[i].name, name) == 0)
            return B->f[i].value;
    return 0;
}

/* Offset of the k-th field called `name`; 0 (inside the header) if none. */
static size_t blob_at(const blob_format *B, const char *name, size_t k)
{
    for (size_t i = 0; i < B->n; ++i)
        if (strcmp(B->f[i].name, name) == 0 && k-- == 0)
            return B->f[i].at;
    return 0;
}

/* A length of the document's section "Encoding of fields". */
static uint64_t blob_extent(const blob_format *B, const char *text)
{
    const uint64_t dim = blob_value(B, "shape.dim"), dh = blob_value(B, "shape.method") == 2 ? dim : 0;
    const uint64_t p = (dim + 1) * (dim + 2) / 2;
    uint64_t v = 1;
    char buf[32];
    snprintf(buf, sizeof buf, "%s", text);
    for (char *t = strtok(buf, "*"); t; t = strtok(NULL, "*"))
        v *= strcmp(t, "dim") == 0 ? dim : strcmp(t, "dh") == 0 ? dh : strcmp(t, "p") == 0 ? p
             : strcmp(t, "gram") == 0 ? p * (p + 1) / 2 : strtoull(t, NULL, 10);
    return v;
}

static int blob_walk(const unsigned char *b, size_t stop, const blob_line *lines, int from, int to,
                     blob_format *B)
{
    for (int i = from; i < to; ++i) {
        const blob_line *L = &lines[i];
        if (L->kind == 1 || L->kind == 2) {
            int depth = 1, j = i + 1;
            for (; j < to && depth > 0; ++j)
                depth += lines[j].kind == 1 || lines[j].kind == 2 ? 1 : lines[j].kind == 3 ? -1 : 0;
            const uint64_t v = blob_value(B, L->name);
            const uint64_t times = L->kind == 1 ? v : (L->has_value ? v == L->value : v != 0);
            for (uint64_t k = 0; k < times; ++k)
                if (blob_walk(b, stop, lines, i + 1, j - 1, B) != 0)
                    return -1;
            i = j - 1;
            continue;
        }
        if (L->kind == 3)
            return -1; /* an end without its block */
        const char *t = L->type;
        const size_t unit = strncmp(t, "u8", 2) == 0 || strncmp(t, "bool8", 5) == 0 || strncmp(t, "enum8", 5) == 0 ? 1
                            : strncmp(t, "u64", 3) == 0 || strncmp(t, "f64", 3) == 0                             ? 8
                                                                                                                  : 4;
        const char *open = strchr(t, '[');
        uint64_t count = 1;
        if (open) {
            char extent[32];
            snprintf(extent, sizeof extent, "%.*s", (int)strcspn(open + 1, "]"), open + 1);
            count = blob_extent(B, extent);
        }
        if (count > (stop - B->end) / unit)
            return -1;
        if (B->n == B->cap) {
            B->cap = B->cap ? 2 * B->cap : 256;
            B->f = (blob_field *)realloc(B->f, B->cap * sizeof *B->f);
            if (!B->f)
                return -1;
        }
        blob_field *F = &B->f[B->n++];
        snprintf(F->name, sizeof F->name, "%s", L->name);
        F->at = B->end;
        F->size = unit * count;
        F->value = count == 1 && strncmp(t, "f64", 3) != 0 ? get_le(b + B->end, (int)unit) : 0;
        B->end += F->size;
    }
    return 0;
}

/* Walks the blob's payload with the listing of its version: 0 if the fields
 * cover it exactly, -1 if not (or the document has no such listing). */
static int blob_format_parse(const unsigned char *b, size_t len, blob_format *B)
{
    static blob_line lines[512];
    memset(B, 0, sizeof *B);
    B->end = BLOB_HEADER;
    if (len < BLOB_HEADER + 4)
        return -1;
    const int n = blob_format_listing(get_u32(b + BLOB_VERSION), lines, 512);
    if (n <= 0 || blob_walk(b, len - 4, lines, 0, n, B) != 0)
        return -1;
    return B->end == len - 4 ? 0 : -1;
}

static void blob_format_free(blob_format *B)
{
    free(B->f);
    memset(B, 0, sizeof *B);
}

#endif
