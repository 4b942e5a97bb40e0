/* Command-line parsing shared by the quadrotor examples. */
#ifndef EXAMPLE_ARGS_H
#define EXAMPLE_ARGS_H

/* Reads `text`, the value of option `opt`, as a decimal integer in [lo, hi]
 * into *out: 0, or 1 after a message on stderr (also for a missing value). */
int parse_count(const char *opt, const char *text, unsigned long long lo, unsigned long long hi,
                unsigned long long *out);

#endif
