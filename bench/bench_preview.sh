#!/usr/bin/env bash
# The preview benchmark of docs/benchmarks.md ("preview"): Kang 2010's figure 14 on
# llvmpipe. Renders bench/preview_bench.toml (a pitted brushed plane covering the
# frame) at 1024² with every technique, all measured in one run (round-robin rounds,
# median per technique, CPU clock around glFinish; the ratios are medians of the
# ratios within each round), once per GL backend, and prints the
# tables with the ratios that have targets (mdf / nmap, mdf-jacobian / nmap,
# mobius / nmap).
#
#   bench/bench_preview.sh [BUILD_DIR] [FRAMES]     (defaults: build/release, 120)
# Environment: LP_NUM_THREADS (llvmpipe's threads; unset: one per core); BENCH_SCENE and
# BENCH_SIZE another scene and side (bench/bench_mesh_preview.sh: a 1 M-triangle mesh).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build/release}"
frames="${2:-120}"
exe="$build/cli/mdfbake"
[ -x "$exe" ] || { echo "bench_preview: $exe not found; build the mdfbake target first" >&2; exit 2; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

for gl in osmesa egl; do
  json="$("$exe" preview "${BENCH_SCENE:-$here/preview_bench.toml}" --gl "$gl" \
            --size "${BENCH_SIZE:-1024}" --frames "$frames" \
            --warmup 5 --json -o "$out/sheet_$gl.png")"
  python3 - "$gl" "$json" <<'PY'
import json, sys
gl, doc = sys.argv[1], json.loads(sys.argv[2])
rows = {r["technique"]: r for r in doc["timing"]}
print(f"\n{gl}: {doc['gl']}, {doc['size']}x{doc['size']}, {doc['frames']} frames per technique")
names = list(rows)
print("| Tech | " + " | ".join(names) + " |")
print("|---" * (len(names) + 1) + "|")
print("| Cost | " + " | ".join(f"{rows[n]['cost']:.3f}" for n in names) + " |")
print("| FPS | " + " | ".join(f"{rows[n]['fps']:.1f}" for n in names) + " |")
print("| ms/frame | " + " | ".join(f"{rows[n]['msPerFrame']:.2f}" for n in names) + " |")
# The ratio within each round (the techniques of a round are timed seconds apart), then
# the median over the rounds: a slow phase of the machine falls on both sides of it.
def paired(a, b):
    r = sorted(x / y for x, y in zip(rows[a]["roundsMs"], rows[b]["roundsMs"]))
    n = len(r)
    return r[n // 2] if n % 2 else 0.5 * (r[n // 2 - 1] + r[n // 2])
# Beside it the ratio of the fastest rounds: what each technique costs when nothing
# slows it (interference on a shared machine only ever adds time).
def fastest(a, b):
    return min(rows[a]["roundsMs"]) / min(rows[b]["roundsMs"])
for n, limit in (("mdf", 1.05), ("mdf-jacobian", 1.10), ("mobius", 1.10)):
    r = paired(n, "nmap")
    print(f"{n} / nmap, fastest rounds = {fastest(n, 'nmap'):.3f}")
    print(f"{n} / nmap = {r:.3f} (target <= {limit}: {'met' if r <= limit else 'NOT met'})")
PY
done
