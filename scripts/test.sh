#!/usr/bin/env bash
# Installs what is missing, builds mdfbake (Release) and runs the whole test suite
# through CTest, then builds and runs it again under AddressSanitizer + UBSan (the asan
# preset), then builds the libFuzzer targets (the fuzz preset) and runs each for a
# bounded time, failing on a crash (scripts/fuzz.sh; docs/robustness.md). CI (.ci/run)
# runs exactly this; how long it takes is in README.md.
# MDF_ASAN=0 skips the sanitizer pass, MDF_FUZZ=0 the fuzzing; MDF_FUZZ_SECONDS sets the
# seconds a target (default 15).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
start=$(date +%s)
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release
echo "test.sh: Release build and tests took $(( $(date +%s) - start )) s"
if [ "${MDF_ASAN:-1}" = 1 ]; then
  start=$(date +%s)
  cmake --preset asan >/dev/null
  cmake --build --preset asan
  ctest --preset asan
  echo "test.sh: ASan+UBSan build and tests took $(( $(date +%s) - start )) s"
fi
if [ "${MDF_FUZZ:-1}" = 1 ]; then
  start=$(date +%s)
  FUZZ_SECONDS="${MDF_FUZZ_SECONDS:-15}" scripts/fuzz.sh
  echo "test.sh: fuzz build and runs took $(( $(date +%s) - start )) s"
fi
