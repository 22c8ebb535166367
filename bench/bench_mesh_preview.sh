#!/usr/bin/env bash
# The mesh preview benchmark of docs/benchmarks.md ("meshes"): the preview of a
# 1 M-triangle mesh at 512² on llvmpipe, every technique's cost per frame against nmap's
# as bench/bench_preview.sh measures them on the plane. The mesh is a wavy sheet of
# 708 x 707 quads (1 001 112 triangles) with UVs, written here as OBJ; its tangents come
# from MikkTSpace, as for any mesh without them. It fills the frame, as the plane does.
#
#   bench/bench_mesh_preview.sh [BUILD_DIR] [FRAMES]     (defaults: build/release, 60)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build/release}"
frames="${2:-60}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
python3 - "$dir/sheet.obj" <<'PY'
import math, sys
nx, ny = 708, 707
with open(sys.argv[1], "w") as f:
    for j in range(ny + 1):
        for i in range(nx + 1):
            u, v = i / nx, j / ny
            x, y = 2 * u - 1, 2 * v - 1
            z = 0.03 * math.sin(6 * math.pi * u) * math.cos(4 * math.pi * v)
            f.write(f"v {x:.6f} {y:.6f} {z:.6f}\nvt {u:.6f} {v:.6f}\n")
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i + 1
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            f.write(f"f {a}/{a} {b}/{b} {c}/{c}\nf {a}/{a} {c}/{c} {d}/{d}\n")
PY
sed -e 's|^shape = "plane"|mesh = "sheet.obj"|' -e '/^size = 2.0$/d' -e '/^segments = /d' \
    -e 's|^title = .*|title = "benchmark: a pitted brushed mesh of 1 M triangles covering the frame"|' \
    "$here/preview_bench.toml" > "$dir/scene.toml"
echo "bench_mesh_preview: $(grep -c '^f ' "$dir/sheet.obj") triangles, $(du -m "$dir/sheet.obj" | cut -f1) MB of OBJ"
MDFBAKE_MAX_MESH_BYTES=$((1 << 30)) BENCH_SCENE="$dir/scene.toml" BENCH_SIZE=512 \
  "$here/bench_preview.sh" "$build" "$frames"
