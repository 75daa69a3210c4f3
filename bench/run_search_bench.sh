#!/usr/bin/env bash
# Runs the search benchmark (it builds nothing) and makes the Markdown table of
# docs/performance.md.
#
# Usage: bench/run_search_bench.sh [BUILD_DIR] [OUT_PREFIX] [extra Google Benchmark options...]
#   BUILD_DIR   a configured and built tree with SPHNS_BUILD_BENCH=ON (default build/bench), e.g.
#               cmake --preset bench && cmake --build build/bench -j2
#   OUT_PREFIX  where to write OUT_PREFIX.json (raw results), .md (table), .txt (console and
#               machine); default build/bench/search_bench
# Example: bench/run_search_bench.sh build/bench /tmp/sb --benchmark_filter='W2/double'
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
