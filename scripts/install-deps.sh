#!/usr/bin/env bash
# Installs the Debian packages hexflesh needs to build and test. Idempotent; run as root.
# Only packages that are missing are installed, so a second run is quick and touches nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libtbb-dev libhdf5-dev hdf5-tools
  libopenvdb-dev libnanovdb-dev libboost-iostreams-dev libblosc-dev libdeflate-dev
  libembree-dev libassimp-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libxxhash-dev libgtest-dev libgmock-dev libtinygltf-dev libhwy-dev
  calculix-ccx
  snakemake slurm-wlm munge
  libvtk9-dev xvfb xauth libgl1-mesa-dri
  chromium firefox-esr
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

# From the npm registry into the checkout's .node/ (ignored by git), at fixed versions: three.js and esbuild,
# which the build bundles into the report viewer (stages/report/CMakeLists.txt); Playwright's core, which
# drives Debian's chromium in the viewer's browser test, and Puppeteer's core Debian's firefox-esr (over
# WebDriver BiDi; Playwright drives only its own Firefox builds); the Khronos glTF-Validator, for the tests of
# hexflesh-simulate's .glb files. Node.js and npm come with the machine.
root="$(cd "$(dirname "$0")/.." && pwd)"
node_packages=(three@0.187.0 esbuild@0.28.2 playwright-core@1.66.0 puppeteer-core@26.3.0 gltf-validator@2.0.0-dev.3.10)
if ! command -v npm > /dev/null; then
  echo "install-deps.sh: npm is missing: the report viewer cannot be built (install Node.js and npm)" >&2
  exit 1
fi
wanted=()
for package in "${node_packages[@]}"; do
  name="${package%@*}" version="${package##*@}"
  if ! grep -qs "\"version\": \"$version\"" "$root/.node/node_modules/$name/package.json"; then
    wanted+=("$package")
  fi
done
if [ ${#wanted[@]} -gt 0 ]; then
  echo "install-deps.sh: installing ${wanted[*]} into $root/.node"
  npm install --silent --no-audit --no-fund --save-exact --prefix "$root/.node" "${wanted[@]}" > /dev/null
fi
