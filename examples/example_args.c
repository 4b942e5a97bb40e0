#include "example_args.h"

#include <stdio.h>
#include <stdlib.h>

int parse_count(const char *opt, const char *text, unsigned long long lo, unsigned long long hi,
                unsigned long long *out)
{
    char *end;
    const unsigned long long v = text ? strtoull(text, &end, 10) : 0;
    if (!text || *end || v < lo || v > hi) {
        fprintf(stderr, "%s: expected an integer in [%llu, %llu]\n", opt, lo, hi);
        return 1;
    }
    *out = v;
    return 0;
}
