#!/usr/bin/env bash
# Rebuilds data/small/armadillo from the Stanford Armadillo (hexflesh-prepare-example armadillo).
# Deterministic: a second run writes the same bytes.
#   data/small/armadillo/prepare.sh [build folder, default build] [armadillo.obj]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="$(realpath "${1:-$root/build}")"
source="${2:-$root/../shared/data/real/armadillo.obj}"
"$build/tools/prepare-example/hexflesh-prepare-example" armadillo --source "$source" --output "$here"
