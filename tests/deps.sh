# Installs the Debian 12 packages libnpgpe's build, tests and demo use, when missing.
# Sourced by tests/run-all.sh and examples/run-demo.sh; pass the package names.
npgpe_install_missing() {
    local missing=()
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "installing: ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

NPGPE_BUILD_PACKAGES=(meson ninja-build pkg-config gcc g++ libeigen3-dev libgsl-dev libcmocka-dev)
# What the full test setup uses beyond the build: the Fortran binding, the
# ABI baseline, the Python binding, the manual, and the CMake and man-page
# users of an installed prefix.
NPGPE_TEST_PACKAGES=(gfortran abigail-tools python3-numpy doxygen cmake man-db)
