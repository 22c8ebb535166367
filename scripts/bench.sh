#!/usr/bin/env bash
# Builds the Release benchmarks and runs them; prints the ratios that
# have targets (docs/benchmarks.md explains the numbers).
#
#   scripts/bench.sh [--quick] [--proto] [build-dir]
#
#   build-dir  default build/bench (configured Release, tests off)
#   --quick    one repetition, short runs: a smoke test, not numbers to report
#   --proto    also build and run the prototypes (bench/proto_*.cpp)
#
# Environment: REPS (default 9), MIN_TIME (seconds per repetition of one benchmark,
# default 0.1), JOBS (build parallelism, default 2). Raw results are kept as CSV in
# <build-dir>/bench-results/. Timings on a shared machine are disturbed by whatever
# else runs: the load average is printed before and after; repeat when it is high.
set -euo pipefail

cd "$(dirname "$0")/.."
quick=0
proto=0
build=build/bench
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    --proto) proto=1 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "bench.sh: unknown option $arg" >&2; exit 2 ;;
    *) build=$arg ;;
  esac
done
reps=${REPS:-9}
min_time=${MIN_TIME:-0.1}
if [ "$quick" = 1 ]; then reps=1; min_time=0.05; fi

targets=(bench_mdf bench_lut)
[ "$proto" = 1 ] && targets+=(proto_math proto_lut proto_count)

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMDF_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"${JOBS:-2}" --target "${targets[@]}"

out="$build/bench-results"
mkdir -p "$out"
echo "machine: $(nproc) CPUs, $(lscpu | sed -n 's/^Model name: *//p' | head -1); $(date -u +%F)"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"

# run NAME [extra flags...]: CSV of every repetition (interleaved) into $out/NAME.csv
run() {
  local name=$1
  shift
  local flags=(--benchmark_format=csv --benchmark_min_time="$min_time")
  if [ "$reps" -gt 1 ]; then
    flags+=(--benchmark_repetitions="$reps" --benchmark_enable_random_interleaving=true)
  fi
  "$build/bench/$name" "${flags[@]}" "$@" >"$out/$name.csv" 2>"$out/$name.log"
}

# The fastest repetition of each benchmark, not the median: this VM's speed moves in
# phases of seconds by up to 1.7x, interference only adds time, and a median of 5 still
# caught a slow phase often enough to move a ratio by 0.3 (docs/benchmarks.md).
# min_rows CSV: "name real cpu unit" per benchmark, the aggregate rows dropped
min_rows() {
  awk -F, '
    NR == 1 { next }
    { gsub(/"/, "", $1) }
    $1 ~ /_(mean|median|stddev|cv)$/ { next }
    !($1 in cpu) || $4 < cpu[$1] { real[$1] = $3; cpu[$1] = $4; unit[$1] = $5 }
    END { for (n in cpu) print n, real[n], cpu[n], unit[n] }' "$1"
}

# table CSV: name, real and CPU time of the fastest repetition, unit; sorted
table() {
  min_rows "$1" | awk '{ printf "  %-52s %10.2f %10.2f %s\n", $1, $2, $3, $4 }' | sort
}

# ratios CSV FAMILY: CPU-time ratio of each variant to nmap within FAMILY/<type>/
ratios() {
  min_rows "$1" | awk -v fam="$2" '
    { split($1, p, "/");
      if (p[1] == fam) { t[p[2] "/" p[3]] = $3; types[p[2]] = 1 } }
    END {
      for (ty in types) {
        base = t[ty "/nmap"]
        if (base == "") continue
        printf "  %-6s %-9s", fam, ty
        split("aniso frame mdf mdf-jacobian mobius", vs, " ")
        for (k = 1; k <= 5; ++k)
          if (t[ty "/" vs[k]] != "") printf "  %s/nmap %.2f", vs[k], t[ty "/" vs[k]] / base
        printf "\n"
      }
    }'
}

echo
echo "== bench_mdf: ns per evaluation, per batch of 4096 for batch/ and batch_shared/ (fastest of $reps; real, CPU)"
run bench_mdf
table "$out/bench_mdf.csv"
echo
echo "== ratios to nmap (CPU time; targets: mdf <= 1.3, mdf-jacobian and mobius <= 1.5)"
for fam in eval batch batch_shared eval_disk eval_inline eval_hoisted brdf; do ratios "$out/bench_mdf.csv" "$fam"; done

echo
echo "== bench_lut: bake of 64^4 entries in ms (target <= 500 ms with 2 threads), lookup in ns"
run bench_lut
table "$out/bench_lut.csv"

if [ "$proto" = 1 ]; then
  echo
  echo "== PROTOTYPES (bench/proto_*: not libmdf)"
  run proto_math
  table "$out/proto_math.csv"
  reps=$(( reps < 3 ? reps : 3 )) run proto_lut  # 32 bakes: 3 repetitions at most
  table "$out/proto_lut.csv"
  "$build/bench/proto_lut" --check
  if command -v valgrind >/dev/null; then
    echo
    echo "== instructions per evaluation (callgrind; does not depend on the load)"
    valgrind --tool=callgrind --callgrind-out-file="$out/proto_count.callgrind" \
      "$build/bench/proto_count" >/dev/null 2>&1
    # Impl 0 = libmdf, 1 = prototype; Variant 0..5 = aniso nmap frame mdf mdf-jacobian mobius
    callgrind_annotate --inclusive=yes "$out/proto_count.callgrind" 2>/dev/null |
      sed -nE 's/^ *([0-9,]+) .*sweep<(float|double), \(\(anonymous namespace\)::Impl\)([01]), \(mdf::Variant\)([0-5])>.*/\1 \2 \3 \4/p' |
      awk 'BEGIN { split("aniso nmap frame mdf mdf-jacobian mobius", v, " ") }
           { gsub(",", "", $1); printf "  %-7s %-7s %-13s %6.0f\n", ($3 ? "proto" : "libmdf"), $2, v[$4 + 1], $1 / 4096 }' |
      sort
  fi
fi

echo
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
