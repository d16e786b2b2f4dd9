#!/usr/bin/env bash
# Installs every Debian 12 package overcast needs to build, test, bench and demo (slurm-wlm and
# munge: the sharded-bake test runs a private Slurm cluster, tests/slurm/; nothing is configured or
# started system-wide; chromium: the browser test of `overcast report`, tests/cli/browser/;
# pybind11, NumPy and pytest: the Python module, python/, and its tests; blender: the add-on's
# headless test, blender/).
# Idempotent: when every package is already installed it does not call apt-get at all.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  clang-format clang-tidy clang-14 libclang-rt-14-dev
  libembree-dev libdraco-dev libmeshoptimizer-dev libopenexr-dev libtinygltf-dev libstb-dev
  libglm-dev libeigen3-dev libzstd-dev libxxhash-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  libvulkan-dev vulkan-tools glslc spirv-tools mesa-vulkan-drivers vulkan-validationlayers
  nodejs chromium ffmpeg
  slurm-wlm munge python3
  python3-dev pybind11-dev python3-numpy python3-pytest blender
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm packages, pinned, kept in .cache/npm: the Khronos glTF-Validator for the export test and
# playwright-core (the driver only: it uses Debian's /usr/bin/chromium, it downloads no browser)
# for the report's browser test.
root=$(cd "$(dirname "$0")/.." && pwd)
GLTF_VALIDATOR_VERSION=2.0.0-dev.3.10
PLAYWRIGHT_CORE_VERSION=1.57.0
install_npm_package() {  # NAME VERSION
  local name=$1 version=$2 dir="$root/.cache/npm"
  if [ -f "$dir/node_modules/$name/package.json" ] &&
     grep -q "\"version\": *\"$version\"" "$dir/node_modules/$name/package.json"; then
    return 0
  fi
  if ! command -v npm >/dev/null 2>&1; then
    echo "bootstrap: npm not found; the tests that need $name will be skipped" >&2
    return 0
  fi
  echo "bootstrap: installing $name@$version into .cache/npm"
  mkdir -p "$dir"
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --prefix "$dir" --no-audit --no-fund --loglevel=error \
    "$name@$version" >/dev/null ||
    echo "bootstrap: could not install $name; the tests that need it will be skipped" >&2
}
install_npm_packages() {
  install_npm_package gltf-validator "$GLTF_VALIDATOR_VERSION"
  install_npm_package playwright-core "$PLAYWRIGHT_CORE_VERSION"
}

if ((${#missing[@]} == 0)); then
  echo "bootstrap: all ${#PACKAGES[@]} packages present"
  install_npm_packages
  exit 0
fi

echo "bootstrap: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "bootstrap: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_npm_packages
echo "bootstrap: done"
