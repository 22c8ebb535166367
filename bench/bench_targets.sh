#!/usr/bin/env bash
# The engine targets' benchmarks of docs/benchmarks.md ("engine targets"):
#   1. all five targets from one 2048² surface against the gltf target alone, side by side
#      (farm-bench --vs: runs in turn, the ratio pair by pair);
#   2. the occlusion of a 2048² pit map, 64 rays a texel, in process (bench_occlusion: the
#      tracing alone, the map drawn before the timing);
#   3. a 4096² 16-bit PNG normal map in, BC5 KTX2 with every mip out, against maketx making
#      its mipped .tx of the same file, side by side (farm-bench --vs).
# farm-bench prints min, median and max of each figure: quote the medians.
#
#   bench/bench_targets.sh [BUILD_DIR] [THREADS]     (defaults: build/release, 2; RUNS=3)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build/release}"
threads="${2:-2}"
runs="${RUNS:-3}"
mdfbake="$build/cli/mdfbake"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
pits="--size 2048 --count 4000 --radius 0.004:0.012 --stretch 1:8 --orientation brushed --samples 2"
echo "== 1. five targets (A) against the gltf target alone (B), 2048²"
# shellcheck disable=SC2086
farm-bench -n "$runs" --timeout 900 \
  --vs "$mdfbake export $pits --threads $threads --target gltf --target-dir $dir/a -q" -- \
  "$mdfbake" export $pits --threads "$threads" --target gltf --target unreal --target unity-urp \
  --target unity-hdrp --target godot --target-dir "$dir/b" -q
echo "== 2. occlusion of a 2048² pit map, 64 rays a texel"
"$build/bench/bench_occlusion" 2048 64 "$threads" 1
echo "== 3. 4096² 16-bit PNG in, BC5 KTX2 with every mip (A), against maketx (B)"
"$mdfbake" pits --size 4096 --count 20000 --radius 0.002:0.006 --bits 16 --threads "$threads" \
  -o "$dir/in.png" -q
printf '[normal_map]\nfile = "in.png"\n' >"$dir/in.toml"
farm-bench -n "$runs" --timeout 900 --vs "maketx --threads $threads $dir/in.png -o $dir/in.tx" -- \
  "$mdfbake" export "$dir/in.toml" --threads "$threads" --normal-ktx2 "$dir/in.ktx2" -q
