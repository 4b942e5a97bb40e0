/* Streaming statistics: telling as it goes, a batch of 10^6 runs in the same
 * memory as a batch of 10^2. Measured as the bytes the process holds on the
 * heap (glibc's mallinfo2) once the handle is set up and again after the
 * batch: equal for both batch sizes, and unchanged by the run. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "../test_main.h"
#include <malloc.h>
#include <stdlib.h>

#include "helpers.h"

static size_t heap_in_use(void) { return mallinfo2().uordblks; }

/* Heap bytes held with the handle set up, and after its batch and step. */
static void run_one_step(size_t batch, size_t *set_up, size_t *after)
{
    quadratic q = quadratic_make(6);
    double mu0[6] = {0}, sigma[6] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
    npgpe *h = NULL;
    assert_int_equal(npgpe_create(&h, NPGPE_NEWTON, 6, mu0, sigma, batch, 1), NPGPE_OK);
    assert_int_equal(npgpe_set_max_pending(h, 16), NPGPE_OK);
    *set_up = heap_in_use();
    assert_int_equal(run_batch(h, quadratic_objective, &q, NULL, NULL), NPGPE_OK);
    *after = heap_in_use();
    npgpe_destroy(h);
}

static void test_batch_of_a_million_in_constant_memory(void **state)
{
    (void)state;
    size_t small_set_up, small_after, large_set_up, large_after;
    /* Under an allocator that replaces glibc's (valgrind, some sanitizers)
     * mallinfo2 does not see the heap: say so instead of passing on zeros. */
    const size_t before = heap_in_use();
    char *volatile probe = malloc(1 << 16); /* volatile: the compiler may not elide it */
    const int visible = probe && heap_in_use() >= before + (1 << 16);
    free(probe);
    if (!visible)
        skip();
    run_one_step(100, &small_set_up, &small_after); /* warm-up: one-time allocations of the process */
    run_one_step(100, &small_set_up, &small_after);
    run_one_step(1000000, &large_set_up, &large_after);
    print_message("heap in use: batch 1e2 %zu -> %zu bytes, batch 1e6 %zu -> %zu bytes\n", small_set_up,
                  small_after, large_set_up, large_after);
    /* Anything that grew with the batch would be megabytes at 10^6; allow the
     * allocator's chunk rounding of a differently sized, freed setup table. */
    assert_true(large_set_up < small_set_up + 1024 && small_set_up < large_set_up + 1024);
    assert_int_equal(small_after, small_set_up);
    assert_int_equal(large_after, large_set_up);
}

NPGPE_TEST_MAIN(
    cmocka_unit_test(test_batch_of_a_million_in_constant_memory),
)
