/* Counts every heap allocation the process makes while armed, and can make a
 * chosen one fail. Without a sanitizer it interposes malloc, calloc, realloc,
 * free, the aligned allocators and every operator new/delete in the test
 * executable (calls from libnpgpe.so and libstdc++ reach them through the PLT);
 * under AddressSanitizer it counts through the sanitizer's allocation hooks
 * and cannot inject failures. */
#ifndef NPGPE_ALLOC_COUNTER_H
#define NPGPE_ALLOC_COUNTER_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    unsigned long allocations; /* malloc, calloc, realloc, aligned forms */
    unsigned long frees;       /* free of a non-NULL pointer */
    unsigned long news;        /* operator new, every form (also counted above) */
    unsigned long deletes;     /* operator delete of a non-NULL pointer */
} alloc_counts;

void alloc_counter_start(void);        /* zero the counts and arm */
alloc_counts alloc_counter_stop(void); /* disarm and return the counts */

/* 1 if the counter has been seen to count (it counts a malloc of its own). */
int alloc_counter_works(void);

/* Failure injection: the n-th allocation (1-based) after this call returns
 * NULL (operator new then throws std::bad_alloc); n = 0 disarms. Returns 0 if
 * this build cannot inject (under a sanitizer). */
int alloc_counter_fail_nth(unsigned long n);
/* Whether the injected failure has happened. */
int alloc_counter_failed(void);
/* Allocations not yet freed since the last alloc_counter_start (its
 * bookkeeping runs whether armed or not). */
long alloc_counter_live(void);

#ifdef __cplusplus
}
#endif

#endif
