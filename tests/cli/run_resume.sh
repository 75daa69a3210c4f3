#!/usr/bin/env bash
# Tests of `sphns run` as a user meets it: real signals, a killed run, bad
# checkpoints, extending a finished run, the surge-front plot and output files that cannot be
# written. Run by CTest (tests/cli/CMakeLists.txt):
#
#   run_resume.sh SPHNS MODE WORK_DIR
#
# MODE: signal-INT | signal-TERM   interrupted by the signal once the first periodic checkpoint
#                                  exists: exit 128 + signal, summary status "interrupted"; resumed
#                                  to the end it equals an uninterrupted run (series.csv without
#                                  the wall-clock columns, every .vtp, particles.pvd, checkpoint.bin)
#       double-INT                 two signals: exit 130 at once, the last checkpoint still resumes
#       kill                       SIGKILL after a periodic checkpoint (the paper's refresh policy,
#                                  unsorted rows: results that depend on the search's history);
#                                  resumed from that checkpoint, the same end
#       bad                        corrupt, truncated, wrong-version, config-mismatch and missing
#                                  checkpoints and refused options: exit 2, the problem named
#       extend                     --resume DIR --set time.end=T equals a run made to T directly
#       plot                       front.png with matplotlib; one line and exit 0 without it
#       full                       a full tmpfs (when mount is permitted) and `ulimit -f`: exit 2
#                                  naming the file, no partial file left
#       not-a-directory            output.directory under a regular file: exit 2 naming it
set -u
sphns=$(realpath "$1")
mode=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
# One thread that sleeps when idle (CTest runs tests side by side on few cores).
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE SPHNS_PYTHON=/bin/false

fail() {
  echo "FAIL ($mode): $*" >&2
  exit 1
}

# A coarse dam break: 512 fluid particles, 4,000 steps (about 2 s in a release build), a row and
# a snapshot every 0.02 s, a checkpoint every 0.04 s.
case_args=(--set threads=1 --set case.column_width=0.4 --set case.column_height=0.8
  --set case.channel_length=1.6 --set case.wall_height=1.0 --set case.spacing=0.025
  --set time.end=0.4 --set output.interval=0.02 --set output.checkpoint_interval=0.04
  --set output.progress=off)

# run_to DIR [ARG...]: the case into DIR. `exec`: started with `&`, $! is the program itself,
# so that the test's signals reach it (not a subshell around it).
run_to() {
  local dir=$1
  shift
  exec "$sphns" run "${case_args[@]}" --set "output.directory=$dir" "$@"
}

# same_results A B: every result file of B equals A's.
same_results() {
  local a=$1 b=$2
  cmp -s <(cut -d, -f1-9 "$a/series.csv") <(cut -d, -f1-9 "$b/series.csv") ||
    fail "$b/series.csv differs from $a/series.csv (wall-clock columns aside)"
  [ "$(cd "$a" && ls ./*.vtp)" = "$(cd "$b" && ls ./*.vtp)" ] || fail "the snapshots of $a and $b differ"
  local n=0
  for f in "$a"/*.vtp; do
    cmp -s "$f" "$b/$(basename "$f")" || fail "$b/$(basename "$f") differs"
    n=$((n + 1))
  done
  [ "$n" -ge 20 ] || fail "only $n snapshots in $a"
  cmp -s "$a/particles.pvd" "$b/particles.pvd" || fail "$b/particles.pvd differs"
  cmp -s "$a/checkpoint.bin" "$b/checkpoint.bin" || fail "$b/checkpoint.bin differs"
}

# wait_for FILE PID: until FILE exists (0) or the process ended (1).
wait_for() {
  for _ in $(seq 6000); do
    [ -e "$1" ] && return 0
    kill -0 "$2" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}

# expect_status WANT COMMAND...: runs it, stderr to err.txt, and checks its exit status.
expect_status() {
  local want=$1
  shift
  ("$@") 2>err.txt >out.txt
  local rc=$?
  [ "$rc" -eq "$want" ] || fail "exit status $rc, expected $want, of: $* ($(cat err.txt))"
}

# expect_error REGEX COMMAND...: exit status 2 and REGEX in the message.
expect_error() {
  local regex=$1
  shift
  expect_status 2 "$@"
  grep -Eq -e "$regex" err.txt || fail "message '$(cat err.txt)' does not match '$regex'"
}

interrupted_then_resumed() {
  local signal=$1 want=$2 signals=$3
  (run_to "$work/reference") 2>/dev/null || fail "the reference run failed"
  run_to "$work/run" 2>err.txt &
  local pid=$!
  wait_for "$work/run/checkpoint.bin" "$pid" || fail "the run ended before its first checkpoint"
  for _ in $(seq "$signals"); do
    kill -s "$signal" "$pid"
  done
  wait "$pid"
  local rc=$?
  [ "$rc" -eq "$want" ] || fail "exit status $rc after SIG$signal, expected $want ($(cat err.txt))"
  if [ "$signals" -eq 1 ]; then
    grep -q '"status": "interrupted"' run/summary.json || fail "summary status is not interrupted"
    grep -q "\"signal\": \"SIG$signal\"" run/summary.json || fail "summary does not name SIG$signal"
    grep -q "continue with: sphns run --resume" err.txt || fail "no resume hint: $(cat err.txt)"
    local steps
    steps=$(grep -E '^  "steps"' run/summary.json | tr -dc 0-9)
    [ "$steps" -lt 4000 ] || fail "the run was not interrupted (steps $steps)"
  fi
  expect_status 0 "$sphns" run --resume "$work/run"
  grep -q '"status": "completed"' run/summary.json || fail "resumed summary is not completed"
  same_results "$work/reference" "$work/run"
}

killed_then_resumed() {
  # Results that depend on the search's history: bit-identical only because every run
  # invalidates the search at its checkpoints.
  case_args+=(--set search.method=verlet-list --set search.refresh=paper --set search.alpha=1.02
    --set sph.sort_neighbours=false)
  (run_to "$work/reference") 2>/dev/null || fail "the reference run failed"
  run_to "$work/run" 2>/dev/null &
  local pid=$!
  wait_for "$work/run/checkpoint.bin" "$pid" || fail "the run ended before its first checkpoint"
  sleep 0.3
  kill -s KILL "$pid"
  wait "$pid"
  local rc=$?
  [ "$rc" -eq 137 ] || fail "exit status $rc: the run ended before SIGKILL"
  [ ! -e run/summary.json ] || fail "a killed run wrote its summary"
  expect_status 0 "$sphns" run --resume "$work/run"
  same_results "$work/reference" "$work/run"
}

# flip_byte FILE OFFSET: the byte at OFFSET inverted.
flip_byte() {
  local old
  old=$(od -An -tu1 -j"$2" -N1 "$1" | tr -d ' ')
  printf "\\x$(printf %02x $((old ^ 255)))" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}

bad_checkpoints() {
  (run_to "$work/done" --set time.end=0.04) 2>/dev/null || fail "the run failed"
  local size
  size=$(stat -c %s done/checkpoint.bin)
  cp -r done flipped && flip_byte flipped/checkpoint.bin $((size - 100))
  expect_error 'flipped/checkpoint\.bin: corrupt: the checksum does not match' \
    "$sphns" run --resume flipped --set time.end=0.08
  cmp -s done/series.csv flipped/series.csv || fail "a refused resume changed series.csv"
  cp -r done truncated && truncate -s $((size / 2)) truncated/checkpoint.bin
  expect_error "truncated/checkpoint\\.bin: truncated: the file ends at byte $((size / 2))" \
    "$sphns" run --resume truncated
  cp -r done version && printf '\x07' | dd of=version/checkpoint.bin bs=1 seek=8 conv=notrunc status=none
  expect_error 'version/checkpoint\.bin: checkpoint format version 7, but this sphns reads version 2' \
    "$sphns" run --resume version
  cp -r done config && sed -i 's/^viscosity = 0.05$/viscosity = 0.08/' config/config.toml
  expect_error 'config/checkpoint\.bin: made with another configuration: sph\.viscosity = 0\.05 in the checkpoint, 0\.08 in' \
    "$sphns" run --resume config
  cp -r done missing && rm missing/checkpoint.bin
  expect_error 'missing: no checkpoint\.bin to resume from' "$sphns" run --resume missing
  expect_error 'nowhere: not the output directory of a run' "$sphns" run --resume nowhere
  expect_error '--set sph\.viscosity: cannot change on --resume' \
    "$sphns" run --resume done --set sph.viscosity=0.1
  cp done/config.toml run.toml
  expect_error '--resume done continues with done/config\.toml: give no CONFIG file' \
    "$sphns" run run.toml --resume done
}

extended() {
  (run_to "$work/reference") 2>/dev/null || fail "the reference run failed"
  (run_to "$work/run" --set time.end=0.2) 2>/dev/null || fail "the first part failed"
  expect_status 0 "$sphns" run --resume "$work/run" --set time.end=0.4
  grep -q 'resuming from the checkpoint at t = 0.2 s (step 2000) to time.end = 0.4 s' err.txt ||
    fail "no resume line: $(cat err.txt)"
  same_results "$work/reference" "$work/run"
}

plotted() {
  expect_status 0 run_to "$work/without" --set time.end=0.04
  [ "$(grep -Ec 'no plot:|surge front plotted' err.txt)" -eq 1 ] ||
    fail "not one line about the plot: $(cat err.txt)"
  grep -q 'no plot: /bin/false cannot import matplotlib.*make it later with: ' err.txt ||
    fail "no matplotlib message: $(cat err.txt)"
  [ ! -e without/front.png ] || fail "front.png without matplotlib"
  if ! /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
    echo "SKIP: /usr/bin/python3 has no matplotlib (Debian: python3-matplotlib)"
    exit 77
  fi
  unset SPHNS_PYTHON
  expect_status 0 run_to "$work/with" --set time.end=0.04
  grep -q 'surge front plotted: .*with/front\.png' err.txt || fail "no plot line: $(cat err.txt)"
  [ "$(head -c 8 with/front.png | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] ||
    fail "with/front.png is not a PNG"
  grep -q '^T,Z$' with/front.csv || fail "with/front.csv has no T,Z header"
}

# no_partial_files DIR: every snapshot is whole and no temporary file is left.
no_partial_files() {
  [ -z "$(find "$1" -name '.*.tmp.*')" ] || fail "temporary files left in $1: $(ls -a "$1")"
  for f in "$1"/*.vtp; do
    [ -e "$f" ] || continue
    [ "$(tail -c 11 "$f")" = "</VTKFile>" ] || fail "$f is not whole"
  done
}

full_disk() {
  mkdir small
  if mount -t tmpfs -o size=96k tmpfs small 2>/dev/null; then
    trap 'umount "$work/small"' EXIT
    expect_error 'small/run/[^ ]+: .*No space left on device' run_to "$work/small/run"
    echo "tmpfs: $(cat err.txt)"
    no_partial_files small/run
  else
    echo "note: mount -t tmpfs is not permitted here; the file size limit below still runs"
  fi
  # With SIGXFSZ ignored, a write past the limit fails with EFBIG. 16 KiB holds config.toml and
  # the series header but not the first snapshot (about 30 KiB).
  expect_error 'limit/particles_00000\.vtp: .*File too large' \
    bash -c 'trap "" XFSZ; ulimit -f 16; exec "$@"' bash "$sphns" run "${case_args[@]}" \
    --set "output.directory=$work/limit"
  echo "ulimit -f: $(cat err.txt)"
  no_partial_files limit
  [ ! -e limit/particles_00000.vtp ] || fail "a partial snapshot is visible"
}

case $mode in
  signal-INT) interrupted_then_resumed INT 130 1 ;;
  signal-TERM) interrupted_then_resumed TERM 143 1 ;;
  double-INT) interrupted_then_resumed INT 130 2 ;;
  kill) killed_then_resumed ;;
  bad) bad_checkpoints ;;
  extend) extended ;;
  plot) plotted ;;
  full) full_disk ;;
  not-a-directory)
    echo "a regular file" >blocker
    expect_error "output\\.directory: cannot create '$work/blocker/out'" run_to "$work/blocker/out"
    ;;
  *) fail "unknown mode" ;;
esac
echo "ok ($mode)"
