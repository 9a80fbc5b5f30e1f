#!/usr/bin/env bash
# Installs the Debian 12 packages lvst needs and builds it into ./build (or $LVST_BUILD_DIR).
# Usage: scripts/setup.sh            (as root, or with sudo available)
#        LVST_SKIP_INSTALL=1 scripts/setup.sh   to only build
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache git
  libopencv-dev libflann-dev liblz4-dev libopenimageio-dev openimageio-tools
  libglm-dev libglfw3-dev libosmesa6-dev libgl-dev
  catch2 libeigen3-dev nlohmann-json3-dev libcli11-dev libtbb-dev libtinyobjloader-dev
  glslang-tools spirv-tools python3-glad xvfb xauth
  libvulkan-dev glslang-dev mesa-vulkan-drivers  # samples/vulkan_render on lavapipe
  chromium  # samples/web's test: headless chromium driven by puppeteer-core (npm, below)
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer (clang only recommends the rt package)
  libsquish-dev libastcenc-dev libtinygltf-dev  # lvst::asset: BC and ASTC planes, KTX2, glTF
)
# Node.js and npm run the independent readers the tests check exported files with (tools/npm:
# ktx-parse, the Khronos gltf-validator) and drive chromium for samples/web. A Node.js from
# elsewhere (NodeSource bundles npm and conflicts with Debian's npm) is used as it is.
command -v npm > /dev/null 2>&1 || PACKAGES+=(nodejs npm)

if [ "${LVST_SKIP_INSTALL:-0}" != "1" ]; then
  missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    echo "setup: installing ${#missing[@]} packages: ${missing[*]}" >&2
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  else
    echo "setup: all ${#PACKAGES[@]} packages present" >&2
  fi
  # The npm packages of the tests, as locked in tools/npm/package-lock.json (nothing is
  # downloaded when the tests run; without them the KTX2 and glTF tests say they skipped them).
  if [ ! -f tools/npm/node_modules/ktx-parse/package.json ] ||
     [ ! -f tools/npm/node_modules/gltf-validator/package.json ]; then
    npm ci --prefix tools/npm --no-audit --no-fund >&2
  fi
  # puppeteer-core for samples/web's test, as locked in its package-lock.json (it uses
  # Debian's chromium and downloads no browser).
  if [ ! -f samples/web/node_modules/puppeteer-core/package.json ]; then
    (cd samples/web && npm ci --no-audit --no-fund --loglevel=error) >&2
  fi
fi

BUILD_DIR="${LVST_BUILD_DIR:-build}"
WERROR=OFF
[ "${CI:-}" = "true" ] && WERROR=ON
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLVST_WARNINGS_AS_ERRORS="$WERROR" >&2
cmake --build "$BUILD_DIR" -j"$(nproc)" >&2
echo "setup: built $BUILD_DIR/bin/lvst" >&2
