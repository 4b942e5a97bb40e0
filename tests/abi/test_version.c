/* The three version sources agree: the header macros this test is compiled
 * with, the library it runs against (npgpe_version, npgpe_version_string)
 * and the release in meson.build (NPGPE_PROJECT_VERSION, passed by
 * tests/abi/meson.build). A program detects a header/library mismatch by
 * exactly this comparison, so it must hold for the library as built. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include <npgpe.h>

#ifndef NPGPE_PROJECT_VERSION
#error "NPGPE_PROJECT_VERSION must be defined by the build"
#endif

static void runtime_version_matches_header_macros(void **state)
{
    (void)state;
    int major = -1, minor = -1, patch = -1;
    npgpe_version(&major, &minor, &patch);
    assert_int_equal(major, NPGPE_VERSION_MAJOR);
    assert_int_equal(minor, NPGPE_VERSION_MINOR);
    assert_int_equal(patch, NPGPE_VERSION_PATCH);
}

static void version_string_is_major_minor_patch_of_the_macros(void **state)
{
    (void)state;
    char expected[64];
    snprintf(expected, sizeof expected, "%d.%d.%d", NPGPE_VERSION_MAJOR, NPGPE_VERSION_MINOR,
             NPGPE_VERSION_PATCH);
    assert_non_null(npgpe_version_string());
    assert_string_equal(npgpe_version_string(), expected);
}

static void header_macros_match_the_release_in_meson_build(void **state)
{
    (void)state;
    char header[64];
    snprintf(header, sizeof header, "%d.%d.%d", NPGPE_VERSION_MAJOR, NPGPE_VERSION_MINOR,
             NPGPE_VERSION_PATCH);
    assert_string_equal(header, NPGPE_PROJECT_VERSION);
}

static void version_accepts_null_outputs(void **state)
{
    (void)state;
    int minor = -1;
    npgpe_version(NULL, NULL, NULL);
    npgpe_version(NULL, &minor, NULL);
    assert_int_equal(minor, NPGPE_VERSION_MINOR);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(runtime_version_matches_header_macros),
        cmocka_unit_test(version_string_is_major_minor_patch_of_the_macros),
        cmocka_unit_test(header_macros_match_the_release_in_meson_build),
        cmocka_unit_test(version_accepts_null_outputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
