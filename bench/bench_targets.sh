#!/usr/bin/env bash
# The engine targets' benchmarks of docs/benchmarks.md ("engine targets"), each the best
# of REPS (default 3) runs of mdfbake export, timed by the shell:
#   1. all five targets from one 2048² surface against the gltf target alone;
#   2. the occlusion of that surface, 64 rays a texel (the unreal target with and without
#      [export] occlusion_rays = 64: the difference is the tracing);
#   3. a 4096² 16-bit PNG normal map in, BC5 KTX2 with every mip out, against maketx making
#      its mipped .tx of the same file, side by side.
#
#   bench/bench_targets.sh [BUILD_DIR] [THREADS]     (defaults: build/release, 2)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build/release}"
threads="${2:-2}"
mdfbake="$build/cli/mdfbake"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
best() {  # best of 3 wall-clock seconds of "$@"
  local b=""
  for _ in $(seq "${REPS:-3}"); do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    b=$(python3 -c "t=$t1-$t0; b='$b'; print(t if not b else min(t, float(b)))")
  done
  printf '%.2f' "$b"
}
pits="--size 2048 --count 4000 --radius 0.004:0.012 --stretch 1:8 --orientation brushed --samples 2"
one=$(best "$mdfbake" export $pits --threads "$threads" --target gltf --target-dir "$dir/a")
all=$(best "$mdfbake" export $pits --threads "$threads" --target gltf --target unreal \
  --target unity-urp --target unity-hdrp --target godot --target-dir "$dir/b")
echo "five targets: $all s, gltf alone: $one s, ratio $(python3 -c "print(round($all/$one, 2))")"
plain=$(best "$mdfbake" export $pits --threads "$threads" --target unreal --target-dir "$dir/c")
occ=$(best "$mdfbake" export $pits --threads "$threads" --target unreal --occlusion-rays 64 \
  --target-dir "$dir/d")
echo "occlusion 2048², 64 rays: $(python3 -c "print(round($occ-$plain, 2))") s (unreal $plain s, with occlusion $occ s)"
"$mdfbake" pits --size 4096 --count 20000 --radius 0.002:0.006 --bits 16 --threads "$threads" \
  -o "$dir/in.png" -q
printf '[normal_map]\nfile = "in.png"\n' >"$dir/in.toml"
ours=$(best "$mdfbake" export "$dir/in.toml" --threads "$threads" --normal-ktx2 "$dir/in.ktx2")
theirs=$(best maketx --threads "$threads" "$dir/in.png" -o "$dir/in.tx")
echo "4096² 16-bit PNG in: BC5 KTX2 $ours s, maketx .tx $theirs s, ratio $(python3 -c "print(round($ours/$theirs, 2))")"
