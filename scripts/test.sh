#!/usr/bin/env bash
# Sets everything up and runs the whole ctest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# ctest runs one test per core: one OpenMP thread each, so that they do not
# oversubscribe the cores (the determinism test sets its own thread counts)
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
cd build
ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" "$@"
