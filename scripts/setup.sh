#!/usr/bin/env bash
# Installs the Debian 12 packages mdfbake needs. Idempotent: quiet when all is there.
set -euo pipefail

packages=(
  cmake g++ pkg-config ninja-build make
  libopenimageio-dev openimageio-tools libopenexr-dev
  libembree-dev libcgal-dev libeigen3-dev
  libosmesa6-dev libegl-dev libegl-mesa0 libgl-dev libgl1-mesa-dri libgbm-dev
  libcli11-dev libtomlplusplus-dev libglm-dev libfmt-dev libtbb-dev
  libxxhash-dev libsleef-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev
  libsquish-dev libtinygltf-dev libtinyobjloader-dev
  fonts-dejavu-core
)

# The npm packages of the suite go into build/npm (git-ignored) when npm is there and
# reaches its registry: ktx-parse, the independent KTX2 reader of tests/export/test_ktx2.cpp,
# gltf-validator, the Khronos glTF-Validator of tests/export/test_export_stage.cpp, and
# three and puppeteer-core, the engine of tests/engine and its driver of Chromium.
# Offline or without npm this does nothing and says nothing; the tests then report which
# check they skipped.
root="$(cd "$(dirname "$0")/.." && pwd)"
npm_packages=()
[ -f "$root/build/npm/node_modules/ktx-parse/package.json" ] || npm_packages+=(ktx-parse@2)
[ -f "$root/build/npm/node_modules/gltf-validator/package.json" ] ||
  npm_packages+=(gltf-validator@2.0.0-dev.3.10)
[ -f "$root/build/npm/node_modules/three/package.json" ] || npm_packages+=(three@0.187.0)
[ -f "$root/build/npm/node_modules/puppeteer-core/package.json" ] ||
  npm_packages+=(puppeteer-core@26.3.0)
if command -v npm >/dev/null 2>&1 && [ ${#npm_packages[@]} -gt 0 ]; then
  (mkdir -p "$root/build/npm" && cd "$root/build/npm" &&
    timeout 60 npm install --no-audit --no-fund --silent --fetch-retries=0 "${npm_packages[@]}" \
      >/dev/null 2>&1) || true
fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=()
for p in "${packages[@]}"; do
  installed "$p" || missing+=("$p")
done
# Chromium, the browser of tests/engine (headless, WebGL2 on SwiftShader), is optional:
# installed when apt-get can, quietly; without it the engine test says it skipped.
optional=()
installed chromium || optional+=(chromium)
# Bazel (Debian's bazel-bootstrap) and nginx (a WebDAV remote cache) for tests/bazel: the
# rules of bazel/mdfbake.bzl in Bazel's sandbox, its disk and remote caches. Optional too.
for p in bazel-bootstrap nginx; do installed "$p" || optional+=("$p"); done
[ ${#missing[@]} -eq 0 ] && [ ${#optional[@]} -eq 0 ] && exit 0

sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq >/dev/null
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  timeout 120 $sudo apt-get update -qq >/dev/null 2>&1 || true
fi
# One package at a time: one that fails or runs out of time (Bazel brings a JRE) costs
# only its own tests.
for p in "${optional[@]}"; do
  timeout 600 $sudo apt-get install -y -qq --no-install-recommends "$p" >/dev/null 2>&1 || true
done
