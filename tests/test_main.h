/* The main() of a cmocka test program that runs one group of tests without
 * group fixtures, from the list of its tests:
 *
 *     NPGPE_TEST_MAIN(
 *         cmocka_unit_test(test_a),
 *         cmocka_unit_test(test_b),
 *     )
 *
 * Include it after <cmocka.h>. */
#ifndef NPGPE_TEST_MAIN_H
#define NPGPE_TEST_MAIN_H

#define NPGPE_TEST_MAIN(...)                                 \
    int main(void)                                           \
    {                                                        \
        const struct CMUnitTest tests[] = {__VA_ARGS__};     \
        return cmocka_run_group_tests(tests, NULL, NULL);    \
    }

#endif
