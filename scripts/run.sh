#!/usr/bin/env bash
# Sets everything up and runs a case (default: the README's example):
#   ./scripts/run.sh [case.prm] [options of fdem-tm3d, e.g. --threads 2]
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
prm=prm/cylinder_cracking_outer_heating_small.prm
# a first argument that is not an option names the case
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  prm=$1
  shift
fi
./build/fdem-tm3d "$prm" "$@"
