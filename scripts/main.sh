#!/usr/bin/env bash
# The main job: build, then
#  1. the paper's dam break (sphns run, default configuration: 10 m x 7 m column, d0 = 0.04 m,
#     rc = 2.6 d0, dt = 1e-4 s, sorted-verlet search with buffered lists) with its tau_s / tau_tot
#     report;
#  2. the paper's sensitivity study (sphns study): tau_s / tau_s,b and tau_tot / tau_tot,b for
#     cell sizes x alpha on windows of the dam break, with study.md and the Fig. 13 / 14 plots;
#  3. the neighbour-search methods side by side on the paper's initial state (Google Benchmark).
# Environment: SPHNS_RUN_END (simulated seconds of the dam break, default 0.2; the paper's full
# run is 1.5), SPHNS_STUDY=quick|full (default quick: a few configurations in under a minute;
# full: the whole study, about 30 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
bin=build/default/apps/sphns/sphns

echo "== 1. the paper's dam break (sphns run)"
"$bin" run --set time.end="${SPHNS_RUN_END:-0.2}" --set output.directory=out/dam_break
echo "summary: out/dam_break/summary.json"

echo "== 2. the sensitivity study (sphns study, ${SPHNS_STUDY:-quick})"
if [ "${SPHNS_STUDY:-quick}" = full ]; then
  "$bin" study --set output.directory=out/study
else
  "$bin" study --quick --set output.directory=out/study
fi
cat out/study/study.md

echo "== 3. the search methods on the paper's initial state (Google Benchmark)"
bench=build/default/bench/sphns_search_bench
if [ -x "$bench" ]; then
  "$bench" --benchmark_filter='^W2/double/.*/build' --benchmark_min_time=0.05
else
  echo "main: $bench was not built" >&2
  exit 1
fi
