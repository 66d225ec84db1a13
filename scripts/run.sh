#!/usr/bin/env bash
# Sets everything up and runs a case (default: the README's example).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
prm=${1:-prm/cylinder_cracking_outer_heating_small.prm}
shift || true
./build/fdem-tm3d "$prm" "$@"
