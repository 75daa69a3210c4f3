#!/bin/bash
# A quick study interrupted by real signals and resumed (docs/study.md, "Interrupt and resume"):
#   1. SIGINT once the journal holds a few measurements: exit 130, every finished measurement in
#      the journal, no study.csv / study.md, no temporary file;
#   2. --resume, SIGTERM a few measurements later: exit 143;
#   3. --resume to the end: exit 0, only the missing measurements taken (progress lines), the
#      journal complete, study.csv with every row of an uninterrupted quick study.
# Leaves a copy of the directory after step 1 in OUT/interrupted (for resume_refusals.sh).
# Usage: resume.sh SPHNS OUT REFERENCE_STUDY_CSV
set -u
sphns=$1 out=$2 reference=$3
dir=$out/study
fail() { echo "resume.sh: $*" >&2; exit 1; }
measured() {
  local n
  n=$(grep -vc '^#' "$dir/measurements.csv" 2>/dev/null)
  echo "${n:-0}"
}

# Starts `sphns study ARGS` in the background, waits until the journal has $1 measurements, sends
# signal $2 and checks the exit status $3. Figures are not needed here (SPHNS_PYTHON=/bin/false).
interrupt() {
  local lines=$1 signal=$2 expected=$3
  shift 3
  SPHNS_PYTHON=/bin/false "$sphns" study "$@" 2>"$out/log" &
  local pid=$! waited=0
  while [ "$(measured)" -lt "$lines" ]; do
    kill -0 $pid 2>/dev/null || break
    sleep 0.02
    waited=$((waited + 1))
    [ $waited -lt 3000 ] || { kill -KILL $pid; fail "no $lines measurements after 60 s"; }
  done
  kill -"$signal" $pid 2>/dev/null
  wait $pid
  local rc=$?
  [ $rc -eq "$expected" ] || fail "SIG$signal: exit $rc, expected $expected$(printf '\n')$(cat "$out/log")"
  grep -q "continue with: sphns study --resume $dir" "$out/log" ||
    fail "SIG$signal: no 'continue with' line"
}

rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
# 6 repeats: 120 measurements of about 10 ms, so that the signals come before the end.
interrupt 4 INT 130 --quick --set output.directory="$dir" --set study.repeats=6
first=$(measured)
for f in study.csv study.md; do
  [ ! -e "$dir/$f" ] || fail "the interrupted study wrote $f"
done
! ls -a "$dir" | grep -q '\.tmp\.' || fail "a temporary file was left: $(ls -a "$dir")"
[ -s "$dir/windows.bin" ] || fail "no windows.bin after the interruption"
cp -r "$dir" "$out/interrupted"

interrupt $((first + 4)) TERM 143 --resume "$dir"
second=$(measured)
[ "$second" -gt "$first" ] || fail "the first resume measured nothing ($first, $second)"
grep -q "reloaded the states of 2 window(s)" "$out/log" || fail "windows.bin was not reloaded"

SPHNS_PYTHON=/bin/false "$sphns" study --resume "$dir" 2>"$out/log" ||
  fail "the last resume failed: $(cat "$out/log")"
total=120
[ "$(measured)" -eq $total ] || fail "the journal has $(measured) measurements, expected $total"
progress=$(grep -c '^sphns study: \[[0-9]*/120\]' "$out/log")
[ "$progress" -eq $((total - second)) ] ||
  fail "the last resume took $progress measurements, expected $((total - second)) missing ones"
grep -q "^sphns study: \[$((second + 1))/120\]" "$out/log" ||
  fail "the last resume did not continue at measurement $((second + 1))"
# The journal holds each measurement once (repeat, window, configuration).
dups=$(grep -v '^#' "$dir/measurements.csv" | cut -d, -f1-3 | sort | uniq -d | wc -l)
[ "$dups" -eq 0 ] || fail "$dups measurements are in the journal twice"
# Every row of an uninterrupted quick study, with the same configuration columns.
diff <(cut -d, -f1-11 "$reference") <(cut -d, -f1-11 "$dir/study.csv") >&2 ||
  fail "study.csv's configuration columns differ from an uninterrupted quick study's"
grep -q "^- Resumed: " "$dir/study.md" || fail "study.md does not say the study was resumed"
echo "resume.sh: interrupted at $first and $second of $total measurements, resumed to the end"
