#!/bin/bash
# `sphns study --resume` refuses, with exit status 2 and a message naming the file, what it
# cannot continue: a corrupt, truncated or foreign journal, a corrupt or truncated windows.bin,
# a changed configuration, a directory without a journal. Uses the interrupted study that
# resume.sh leaves in OUT/interrupted.
# Usage: resume_refusals.sh SPHNS OUT
set -u
sphns=$1 out=$2
fail() { echo "resume_refusals.sh: $*" >&2; exit 1; }
[ -d "$out/interrupted" ] || fail "no interrupted study in $out/interrupted (run resume.sh first)"

# refuse NAME PATTERN EDIT [ARGS]: a fresh copy of the interrupted study, EDIT run in it, then
# `sphns study --resume COPY ARGS` must exit 2 with a message matching PATTERN.
refuse() {
  local name=$1 pattern=$2 edit=$3
  shift 3
  local dir=$out/$name
  rm -rf "$dir" && cp -r "$out/interrupted" "$dir" || fail "$name: cannot copy"
  (cd "$dir" && eval "$edit") || fail "$name: the edit failed"
  "$sphns" study --resume "$dir" "$@" >/dev/null 2>"$dir.err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2: $(cat "$dir.err")"
  grep -Eq -e "$pattern" "$dir.err" || fail "$name: message '$(cat "$dir.err")' does not match '$pattern'"
  echo "$name: $(cat "$dir.err")"
}

journal=measurements.csv
# The last measurement's tau_s changed (its first digit doubled): its checksum no longer matches.
refuse corrupt_line "$journal:[0-9]+: checksum mismatch" \
  "sed -i '\$ s/^\\([^,]*,[^,]*,[^,]*,[^,]*,\\)\\([0-9]\\)/\\1\\2\\2/' $journal"
refuse truncated "$journal:[0-9]+: the line is incomplete" \
  "head -c -7 $journal > j && mv j $journal"
refuse not_a_journal "$journal:1: not an sphns study journal" "echo hello > $journal"
refuse no_journal "$journal: does not exist: no interrupted study" "rm $journal"
refuse other_seed "--set study.seed: cannot change on --resume" true --set study.seed=7
refuse other_threads "--set threads: cannot change on --resume" true --set threads=2
# config.toml edited after the study started: the journal's fingerprint no longer matches.
refuse edited_config "$journal: written by a study with another configuration" \
  "sed -i 's/^seed = .*/seed = 7/' config.toml && grep -q '^seed = 7' config.toml"
refuse corrupt_windows "windows.bin: checksum mismatch" \
  "printf 'X' | dd of=windows.bin bs=1 seek=200 conv=notrunc status=none"
refuse truncated_windows "windows.bin: (checksum mismatch|truncated)" \
  "head -c 1000 windows.bin > w && mv w windows.bin"
refuse foreign_windows "windows.bin: not an sphns study windows file" "echo nope > windows.bin"
