#!/usr/bin/env bash
# Errors and signals under mpirun end every rank, with a message naming the rank, never a hang
# (docs/mpi.md):   error_runs.sh MPIEXEC SPHNS OUT_DIR
# (each case runs under `timeout`: a hang fails the test instead of stalling it).
set -uo pipefail
mpiexec=$1 sphns=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
run() { timeout 300 "$mpiexec" -np 2 --oversubscribe "$sphns" run "$@"; }
fail() { echo "error_runs: $*"; exit 1; }
# The paper's dam break at twice its spacing (11,000 particles): errors and signals do not need
# its 44,000, and the signal's resume runs ~470 steps.
quiet=(--set output.vtk=false --set 'output.progress="off"' --set threads=1 --set case.spacing=0.08)

# 1. Bad input, seen by every rank: exit status 2, the message names the key and the rank (the
#    first rank to abort ends the others, so which ranks print it varies).
run --set time.step=-1 >"$out/bad.log" 2>&1
status=$?
[[ $status -eq 2 ]] || fail "bad input: exit status $status, not 2"
grep -q "^sphns: error: rank [01] of 2: .*time.step: must be > 0" "$out/bad.log" ||
  fail "bad input: no message"

# 2. An error on rank 0 alone (its output directory cannot be made): every rank ends.
run "${quiet[@]}" --set time.end=0.01 --set 'output.directory="/dev/null/run"' >"$out/one.log" 2>&1
status=$?
[[ $status -ne 0 && $status -ne 124 ]] || fail "rank 0's error: exit status $status"
grep -q "rank 0 of 2: .*/dev/null/run" "$out/one.log" || fail "rank 0's error: no message"

# 3. A blow-up (a step far above the stability bound): every rank stops at the same step, rank
#    0 reports it once, summary.json says diverged.
run "${quiet[@]}" --set time.step=0.003 --set time.end=0.5 \
  --set "output.directory=\"$out/diverged\"" >"$out/diverged.log" 2>&1
status=$?
[[ $status -eq 2 ]] || fail "blow-up: exit status $status, not 2"
[[ $(grep -c "sphns: error:" "$out/diverged.log") -eq 1 ]] || fail "blow-up: not one message"
grep -q '"status": "diverged"' "$out/diverged/summary.json" || fail "blow-up: summary"

# 4. SIGTERM to one rank only (mpirun's own forwarding gives the ranks 1 s before SIGKILL,
#    too little for a slow machine): every rank stops after the same step, rank 0 writes the
#    checkpoint and the summary, and the run resumes to its end.
dir="$out/interrupted"
timeout 300 "$mpiexec" -np 2 --oversubscribe "$sphns" run "${quiet[@]}" --set time.end=0.05 \
  --set output.interval=0.001 --set "output.directory=\"$dir\"" >"$out/signal.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
  [[ -f "$dir/series.csv" && $(wc -l <"$dir/series.csv") -ge 4 ]] && break
  sleep 0.5
done
launcher=$(pgrep -P "$pid" | head -1)     # timeout -> mpirun -> the ranks
rank=$(pgrep -P "$launcher" | tail -1)
[[ -n "$rank" ]] || fail "signal: no rank process found"
kill -TERM "$rank"
wait "$pid"
grep -q '"status": "interrupted"' "$dir/summary.json" || fail "signal: summary not interrupted"
[[ -f "$dir/checkpoint.bin" ]] || fail "signal: no checkpoint"
run --resume "$dir" >>"$out/signal.log" 2>&1 || fail "signal: the resume failed"
grep -q '"status": "completed"' "$dir/summary.json" || fail "signal: the resumed run did not end"
echo "error_runs: bad input, one rank's error, a blow-up and a signal end every rank"
