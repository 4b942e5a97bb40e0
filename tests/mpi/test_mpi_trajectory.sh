#!/bin/sh
# The MPI example with 2 ranks on loopback gives the mu trajectory of the
# single-process run with the same seed, bit for bit: once compared inside the
# program (--check) and once here, file against file.
#   test_mpi_trajectory.sh MPIRUN MPI_QUADROTOR
set -eu
mpirun=$1
exe=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
args="--batch 16 --iterations 3 --seed 7"
# shellcheck disable=SC2086
"$exe" --serial $args --trajectory "$dir/one"
# Loopback only: TCP on lo for both the MPI traffic and the launcher's.
# shellcheck disable=SC2086
"$mpirun" --oversubscribe -np 2 --mca btl self,tcp --mca btl_tcp_if_include lo \
    --mca oob_tcp_if_include lo "$exe" $args --check --trajectory "$dir/two"
if ! cmp "$dir/one" "$dir/two"; then
    echo "the 2-rank trajectory differs from the single-process one:" >&2
    diff "$dir/one" "$dir/two" >&2 || true
    exit 1
fi
echo "2-rank trajectory equals the single-process one ($(wc -l < "$dir/one") steps)"
