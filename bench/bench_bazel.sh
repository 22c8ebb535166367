#!/usr/bin/env bash
# Times mdfbake as a build system's action (docs/benchmarks.md, "Across machines"):
#   1. `bazel build` of 100 scenes (bazel/mdfbake.bzl) with nothing to do,
#   2. the same 100 after `bazel clean`, every action from a warm --disk_cache,
#   3. `mdfbake bake --list-outputs` of 1,000 scenes, in one process.
#
#   bench/bench_bazel.sh [build-dir]      build-dir: default build/release (built)
#
# Each figure is the fastest of REPS runs (default 3): on a shared machine interference
# only adds time. Wall seconds from the shell's clock, the client's start-up included; the
# Bazel server is started (and warm) before the timed runs.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=${1:-build/release}
exe=$(realpath "$build/cli/mdfbake")
reps=${REPS:-3}
command -v bazel >/dev/null || {
  echo "bench_bazel: no bazel (Debian bazel-bootstrap)" >&2
  exit 1
}
work=$(mktemp -d)
ws=$work/ws
bz() { (cd "$ws" && bazel --output_user_root="$work/root" --max_idle_secs=120 "$@"); }
trap 'bz shutdown >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

fastest() { # fastest wall time of "$@" over $reps runs; $prepare before each
  local best=""
  for _ in $(seq "$reps"); do
    ${prepare:-true}
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    best=$(echo "$t0 $t1 ${best:-1e9}" | awk '{d = $2 - $1; print (d < $3 ? d : $3)}')
  done
  echo "$best"
}

# A scene of the example's kind (bazel/example/scenes/brushed.toml), its pits seeded by
# $1: each a different action.
scene() {
  cat <<TOML
[render]
size = 16
techniques = ["nmap", "mdf"]
[geometry]
shape = "plane"
[normal_map.pits]
count = 8
radius = [0.02, 0.05]
seed = $1
size = 32
samples = 1
[lut]
delta_res = 2
h_res = 8
[outputs]
normal_map = "normal.png"
lut = "lut.exr"
preview = "preview.png"
TOML
}

mkdir -p "$ws/scenes" "$ws/tools/bin" "$work/many"
echo 'workspace(name = "bench")' >"$ws/WORKSPACE"
cp "$src/bazel/mdfbake.bzl" "$ws/"
cp "$src/bazel/example/tools/BUILD.bazel" "$ws/tools/"
ln -s "$exe" "$ws/tools/bin/mdfbake"
ln -s "$(dirname "$exe")/mdfbake-oiio.so" "$ws/tools/bin/"
for i in $(seq 100); do scene "$i" >"$ws/scenes/s$i.toml"; done
for i in $(seq 1000); do scene "$i" >"$work/many/s$i.toml"; done
(cd "$ws" && "$exe" emit bazel scenes/*.toml -o BUILD.bazel)

echo "bench_bazel: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), bazel-bootstrap $(dpkg-query -W -f='${Version}' bazel-bootstrap 2>/dev/null || echo '?')"
flags=(--jobs=2 --disk_cache="$work/disk-cache" --noshow_progress --color=no --curses=no)
t0=$(date +%s.%N)
bz build "${flags[@]}" //:all >/dev/null 2>&1
t1=$(date +%s.%N)
echo "$t0 $t1" | awk '{printf "100 scenes, cold (every bake runs): %.1f s\n", $2 - $1}'
prepare="" fastest bz build "${flags[@]}" //:all |
  xargs printf '100 scenes, nothing to do:          %.3f s\n'
prepare="bz clean --color=no" fastest bz build "${flags[@]}" //:all |
  xargs printf '100 scenes after clean, disk cache: %.3f s\n'
prepare="" fastest "$exe" bake --list-outputs "$work"/many/*.toml |
  xargs printf 'list-outputs of 1000 scenes:        %.3f s\n'
echo "bench_bazel: load $(cut -d' ' -f1-3 /proc/loadavg)"
