#!/usr/bin/env bash
# Builds the fuzz preset (clang 14, libFuzzer, ASan + UBSan) and runs each fuzz target
# for a bounded time on a copy of its seed corpus (tests/fuzz/<target>/). Crashes are
# written to build/fuzz/crashes/<target>/; add a minimised one to the seed corpus once
# fixed, so that the ordinary suite's replay keeps it fixed. Exits 1 when a target
# crashed (or leaked, or ran out of its memory or time limit). scripts/test.sh, and so
# CI, runs it with FUZZ_SECONDS=15; only the fuzz targets and what they link are built.
#
#   scripts/fuzz.sh                 every target, 30 s each, one a core (FUZZ_JOBS sets how many at once)
#   FUZZ_SECONDS=300 scripts/fuzz.sh eval_csv image_png
#   FUZZ_BUILD_DIR=build/other scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

seconds="${FUZZ_SECONDS:-30}"
build="${FUZZ_BUILD_DIR:-build/fuzz}"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(eval_csv image_png image_exr image_tif mesh_obj mesh_gltf scene_toml bake_state)

build_start=$(date +%s)
cmake --preset fuzz -B "$build" >/dev/null
cmake --build "$build" --target "${targets[@]/#/fuzz_}"
echo "fuzz: the build took $(( $(date +%s) - build_start )) s" >&2

# One target a core (FUZZ_JOBS, default the core count): each runs its full time.
fuzz_one() {
  local t=$1 corpus="$build/corpus/$1" crashes="$build/crashes/$1" status=0
  mkdir -p "$corpus" "$crashes"
  cp -n "tests/fuzz/$t"/* "$corpus"/
  echo "fuzz: $t for ${seconds} s" >&2
  # readImage's limits are lowered in the target, so one allocation over 256 MB or a
  # resident size over 2 GB is a finding. ASan's quarantine of freed blocks counts in the
  # resident size (240 MB of a tiled EXR's 530 MB): kept at 64 MB (docs/robustness.md).
  if ! ASAN_OPTIONS="quarantine_size_mb=64:${ASAN_OPTIONS:-}" \
      "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 \
      -malloc_limit_mb=256 -timeout=20 \
      -artifact_prefix="$crashes/" -print_final_stats=1 "$corpus" 2>"$build/fuzz_$t.log"; then
    echo "fuzz: $t FAILED; see $build/fuzz_$t.log and $crashes/; its end:" >&2
    tail -40 "$build/fuzz_$t.log" >&2
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/fuzz_$t.log" | tail -1)
  peak=$(sed -n 's/^stat::peak_rss_mb: *//p' "$build/fuzz_$t.log" | tail -1)
  found=$(find "$crashes" -type f | wc -l)
  echo "fuzz: $t: ${seconds} s, ${runs:-?} runs, peak ${peak:-?} MB, $found artifact(s) in $crashes" >&2
  return $status
}
export -f fuzz_one
export build seconds
status=0
printf '%s\n' "${targets[@]}" | xargs -P "${FUZZ_JOBS:-$(nproc)}" -I{} bash -c 'fuzz_one "$1"' _ {} || status=1
exit $status
