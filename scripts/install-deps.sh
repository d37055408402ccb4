#!/usr/bin/env bash
# Installs the Debian packages hexflesh needs to build and test. Idempotent; run as root.
# Only packages that are missing are installed, so a second run is quick and touches nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libtbb-dev libhdf5-dev hdf5-tools
  libopenvdb-dev libnanovdb-dev libboost-iostreams-dev libblosc-dev zlib1g-dev
  libembree-dev libassimp-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libxxhash-dev libgtest-dev libgmock-dev libtinygltf-dev
  calculix-ccx
  snakemake slurm-wlm munge
  libvtk9-dev xvfb xauth libgl1-mesa-dri
)

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
else
  echo "install-deps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The Khronos glTF-Validator, for the tests of hexflesh-simulate's .glb files, from the npm registry into
# the checkout's .node/ (ignored by git). Node.js and npm come with the machine; without them the test
# that needs the validator skips, saying so.
root="$(cd "$(dirname "$0")/.." && pwd)"
validator_version=2.0.0-dev.3.10
if command -v npm > /dev/null &&
  ! grep -qs "\"version\": \"$validator_version\"" "$root/.node/node_modules/gltf-validator/package.json"; then
  echo "install-deps.sh: installing gltf-validator $validator_version into $root/.node"
  npm install --silent --no-audit --no-fund --prefix "$root/.node" "gltf-validator@$validator_version" > /dev/null
fi
