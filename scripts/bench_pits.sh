#!/usr/bin/env bash
# Pit maps (results in docs/benchmarks.md, section "pits"):
#   1. bench/bench_pits (Google Benchmark): the field alone, 1024² to 4096², 1 000 to
#      1 000 000 pits, and the placement;
#   2. end to end: `mdfbake pits` writing a 4096² normal map (10 000 pits, 4×4 samples)
#      as 16-bit PNG and as half EXR, against `oiiotool` writing the same map in the same
#      format, run in turn (A B A B ...) with /usr/bin/time; the ratio is taken pair by
#      pair, its median printed.
#
#   scripts/bench_pits.sh [--quick] [build-dir]      (default build/bench, Release)
#
# Environment: RUNS (end-to-end pairs, default 5), JOBS (build parallelism, default 2).
# oiiotool reads an uncompressed float EXR of the very map mdfbake writes (so both
# encode the same pixels; the read is part of oiiotool's time and is printed apart).
set -euo pipefail

cd "$(dirname "$0")/.."
quick=0
build=build/bench
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    -*) echo "bench_pits.sh: unknown option $arg" >&2; exit 2 ;;
    *) build=$arg ;;
  esac
done
runs=${RUNS:-5}
[ "$quick" = 1 ] && runs=1

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMDF_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"${JOBS:-2}" --target bench_pits mdfbake

echo "machine: $(nproc) CPUs, $(lscpu | sed -n 's/^Model name: *//p' | head -1); $(date -u +%F)"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"

filter=.
[ "$quick" = 1 ] && filter='field/side:1024'
"$build/bench/bench_pits" --benchmark_filter="$filter"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mdfbake=$build/cli/mdfbake
args=(pits --size 4096 --count 10000 --radius 0.001:0.008 --radius-dist log-uniform --depth 0.2:1
      --stretch 1:3 --seed 7 --quiet)
"$mdfbake" "${args[@]}" --exr-type float -o "$tmp/map.exr"
oiiotool "$tmp/map.exr" --compression none -o "$tmp/raw.exr"

seconds() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

compare() {  # compare LABEL EXT OIIOTOOL_TYPE MDFBAKE_FLAGS...
  local label=$1 ext=$2 type=$3
  shift 3
  local a b ra=() rb=() ratios=()
  for _ in $(seq "$runs"); do
    a=$(seconds "$mdfbake" "${args[@]}" "$@" -o "$tmp/out.$ext")
    b=$(seconds oiiotool "$tmp/raw.exr" -d "$type" -o "$tmp/ref.$ext")
    ra+=("$a") rb+=("$b") ratios+=("$(awk -v a="$a" -v b="$b" 'BEGIN { print a / b }')")
  done
  printf '%-10s mdfbake %6.2f s   oiiotool %6.2f s   ratio %5.2f (median of %d pairs)\n' "$label" \
    "$(printf '%s\n' "${ra[@]}" | median)" "$(printf '%s\n' "${rb[@]}" | median)" \
    "$(printf '%s\n' "${ratios[@]}" | median)" "$runs"
}

echo "end to end, 4096², 10 000 pits, 4x4 samples (wall seconds):"
compare "png16" png uint16 --bits 16
compare "exr-half" exr half --exr-type half
read_only=$(for _ in $(seq "$runs"); do seconds oiiotool "$tmp/raw.exr" --printstats; done | median)
echo "oiiotool starting, reading the raw input and computing its statistics (no write): $read_only s"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
