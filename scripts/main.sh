#!/usr/bin/env bash
# The main job: build, then compare the neighbour-search methods on the paper's dam-break
# initial state (the SPH run and the study's timing report take over once they exist).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
if [ -x build/default/bench/search_bench ]; then
  build/default/bench/search_bench --benchmark_filter='DamBreak2D' --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true
else
  echo "main: the benchmark program was not built" >&2
  exit 1
fi
# The SPH solver on the paper's dam break with the default configuration (sphns run, issue 3).
# A shortened end time keeps the job short; the full 15,000-step run (1.5 s) is
#   build/default/apps/sphns/sphns run --set output.directory=out/dam_break
build/default/apps/sphns/sphns run --set time.end="${SPHNS_RUN_END:-0.2}" \
  --set output.directory=out/dam_break
