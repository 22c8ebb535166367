#!/usr/bin/env bash
# Times the bake engine as a pipeline sees it (docs/benchmarks.md, "Bake engine"):
#   1. `mdfbake bake` with no file into a clean out/ (the default job),
#   2. the same again with nothing changed (the rebake),
#   3. `mdfbake bake --dry-run` of 1000 scenes (the plan alone).
#
#   scripts/bench_bake.sh [build-dir]      build-dir: default build/release (built)
#
# Each figure is the fastest of REPS runs (default 5): on a shared machine interference
# only adds time. Wall seconds from the shell's clock, the process's start-up included.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
exe=$(realpath "$build/cli/mdfbake")
reps=${REPS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fastest() {  # fastest wall time of "$@" over $reps runs, run in $work; $prepare before each
  local best=""
  for _ in $(seq "$reps"); do
    ${prepare:-true}
    local t0 t1
    t0=$(date +%s.%N)
    (cd "$work" && "$@" >/dev/null 2>&1)
    t1=$(date +%s.%N)
    best=$(echo "$t0 $t1 ${best:-1e9}" | awk '{d = $2 - $1; print (d < $3 ? d : $3)}')
  done
  echo "$best"
}

echo "bench_bake: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
prepare="rm -rf $work/out" fastest "$exe" bake | xargs printf 'default bake, clean out/:  %.3f s\n'
(cd "$work" && "$exe" bake >/dev/null 2>&1)
prepare="" fastest "$exe" bake | xargs printf 'rebake, nothing changed:   %.3f s\n'

mkdir -p "$work/many"
for i in $(seq 1000); do
  cat >"$work/many/s$i.toml" <<TOML
[material]
ex = $((100 + i))
ey = 10
[normal_map.pits]
count = $((10 + i))
radius = 0.05
size = 64
[lut]
delta_res = 2
h_res = 8
[outputs]
dir = "out$i"
normal_map = "n.png"
lut = "lut.exr"
TOML
done
prepare="" fastest "$exe" bake --dry-run --quiet "$work"/many/*.toml | xargs printf 'plan of 1000 scenes:       %.3f s\n'
echo "bench_bake: load $(cut -d' ' -f1-3 /proc/loadavg)"
