#!/usr/bin/env bash
# Runs the search benchmark (it builds nothing) and makes the Markdown table of
# docs/performance.md.
#
# Usage: bench/run_search_bench.sh [BUILD_DIR] [OUT_PREFIX] [extra Google Benchmark options...]
#   BUILD_DIR   a configured and built tree with SPHNS_BUILD_BENCH=ON (default build/bench), e.g.
#               cmake --preset bench && cmake --build build/bench -j2
#   OUT_PREFIX  where to write OUT_PREFIX.json (raw results), .md (table), .txt (console and
#               machine); default build/bench/search_bench
# Examples (a subset: --benchmark_filter is a regular expression searched in the names
# <workload>/<precision>/<method>/<variant>/<phase>; a leading '-' excludes):
#   bench/run_search_bench.sh build/bench /tmp/sb --benchmark_filter='^W2/double/'
#   bench/run_search_bench.sh build/bench /tmp/sb --benchmark_filter='^W3L/.*(sorted-cells|nanoflann)'
#   bench/run_search_bench.sh build/bench /tmp/sb --benchmark_filter='-^W3L/'   # all but 1M
#
# Workload W2t1 (the dam break after 1 s) is read from the cache file $SPHNS_BENCH_W2T1_STATE
# (default BUILD_DIR/bench/dam_break_2d_t1.csv); when it is missing, the program simulates it
# first (10,000 solver steps: about 6 minutes on the 2-core machine) and writes it there.
# OMP_WAIT_POLICY and the other OpenMP variables are taken from the environment and recorded.
#
# Five repetitions, aggregates only, and the repetitions of all benchmarks randomly interleaved,
# so that a noisy neighbour on a shared machine spreads over every method instead of hitting
# one: quote the medians and the ratios measured in the same run.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${1:-build/bench}
out=${2:-$build/search_bench}
shift $(($# < 2 ? $# : 2))

bin=$build/bench/sphns_search_bench
if [[ ! -x $bin ]]; then
  echo "run_search_bench.sh: $bin not found; configure with -DSPHNS_BUILD_BENCH=ON and build" >&2
  exit 2
fi
mkdir -p "$(dirname "$out")"

{
  echo "date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
  echo "commit: $(git -C "$here/.." rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "uptime: $(uptime)"
  for v in OMP_WAIT_POLICY OMP_NUM_THREADS OMP_PROC_BIND GOMP_SPINCOUNT SPHNS_BENCH_W2T1_STATE; do
    echo "$v=${!v-(unset)}"
  done
  free -m | head -n 2
  lscpu | head -n 15
  echo "command: $bin --benchmark_repetitions=5 --benchmark_report_aggregates_only=true" \
    "--benchmark_enable_random_interleaving=true --benchmark_out=$out.json" \
    "--benchmark_out_format=json $*"
} | tee "$out.txt"

"$bin" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true \
  --benchmark_out="$out.json" --benchmark_out_format=json "$@" 2>&1 | tee -a "$out.txt"

echo "uptime after: $(uptime)" | tee -a "$out.txt"
python3 "$here/search_bench_table.py" "$out.json" | tee "$out.md"
