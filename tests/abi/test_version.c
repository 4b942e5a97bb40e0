/* The library this test runs against (npgpe_version, npgpe_version_string)
 * and the header macros it is compiled with each equal the release that
 * meson.build declares (NPGPE_PROJECT_VERSION, passed by tests/abi/meson.build):
 * the library is built from the same header, so comparing the two with each
 * other could not fail; the release is set apart from both. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include <npgpe.h>

#ifndef NPGPE_PROJECT_VERSION
#error "NPGPE_PROJECT_VERSION must be defined by the build"
#endif

/* The release meson.build declares, as three numbers: the truth the library
 * and the header are compared with (neither produced it). */
static void release_numbers(int *major, int *minor, int *patch)
{
    char rest = 0;
    assert_int_equal(sscanf(NPGPE_PROJECT_VERSION, "%d.%d.%d%c", major, minor, patch, &rest), 3);
}

static void library_reports_the_release_in_meson_build(void **state)
{
    (void)state;
    int want_major, want_minor, want_patch;
    release_numbers(&want_major, &want_minor, &want_patch);
    int major = -1, minor = -1, patch = -1;
    npgpe_version(&major, &minor, &patch);
    assert_int_equal(major, want_major);
    assert_int_equal(minor, want_minor);
    assert_int_equal(patch, want_patch);
}

static void library_version_string_is_the_release_in_meson_build(void **state)
{
    (void)state;
    assert_non_null(npgpe_version_string());
    assert_string_equal(npgpe_version_string(), NPGPE_PROJECT_VERSION);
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

NPGPE_TEST_MAIN(
    cmocka_unit_test(library_reports_the_release_in_meson_build),
    cmocka_unit_test(library_version_string_is_the_release_in_meson_build),
    cmocka_unit_test(header_macros_match_the_release_in_meson_build),
    cmocka_unit_test(version_accepts_null_outputs),
)
