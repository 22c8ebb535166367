#!/usr/bin/env bash
# Installs what is missing, builds mdfbake and runs the whole test suite through CTest:
# first the Release build, then the AddressSanitizer + UBSan build (skip it with
# MDF_SKIP_ASAN=1). CI (.ci/run) runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
start=$(date +%s)
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release
echo "test.sh: Release build and tests took $(( $(date +%s) - start )) s"
if [ "${MDF_SKIP_ASAN:-0}" != 1 ]; then
  start=$(date +%s)
  cmake --preset asan >/dev/null
  cmake --build --preset asan
  ctest --preset asan
  echo "test.sh: ASan+UBSan build and tests took $(( $(date +%s) - start )) s"
fi
