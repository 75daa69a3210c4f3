#!/usr/bin/env bash
# A distributed run resumed on another number of ranks (docs/mpi.md):
#   resume_runs.sh MPIEXEC SPHNS SERIAL_DIR OUT_DIR HALF_END END [run arguments...]
# runs the case to HALF_END on 2 ranks, extends it to END on 3 ranks (--resume, --set
# time.end=END), and compares the result with the serial run to END in SERIAL_DIR:
# checkpoint.bin byte for byte and series.csv without its wall-clock columns. Then a short run on
# 3 ranks with snapshots: .pvtp files of one piece per rank, listed in particles.pvd, whose pieces
# hold every particle.
set -euo pipefail
mpiexec=$1 sphns=$2 serial=$3 out=$4 half=$5 end=$6
shift 6
rm -rf "$out"
"$mpiexec" -np 2 --oversubscribe "$sphns" run "$@" --set time.end="$half" \
  --set "output.directory=\"$out\""
"$mpiexec" -np 3 --oversubscribe "$sphns" run --resume "$out" --set time.end="$end"
cmp "$serial/checkpoint.bin" "$out/checkpoint.bin"
cmp <(cut -d, -f1-9 "$serial/series.csv") <(cut -d, -f1-9 "$out/series.csv")
# Snapshots: every one lists 3 pieces, present, whose point counts add up to the whole set (the
# serial run's fluid and boundary; none is lost here).
out="$out/snapshots"
"$mpiexec" -np 3 --oversubscribe "$sphns" run "$@" --set time.end="$half" --set output.vtk=true \
  --set output.interval="$half" --set "output.directory=\"$out\""
count() { grep -o "\"$1\": [0-9]*" "$serial/summary.json" | head -1 | tr -dc 0-9; }
total=$(($(count fluid_remaining) + $(count boundary)))
grep -q 'particles_00000.pvtp' "$out/particles.pvd"
last=$(grep -o 'file="[^"]*"' "$out/particles.pvd" | tail -1 | sed 's/file="//; s/"//')
for snapshot in particles_00000.pvtp "$last"; do
  [[ $(grep -c '<Piece' "$out/$snapshot") -eq 3 ]] || { echo "resume_runs: $snapshot: not 3 pieces"; exit 1; }
  sum=0
  for piece in $(grep -o 'Source="[^"]*"' "$out/$snapshot" | sed 's/Source="//; s/"//'); do
    n=$(grep -a -o 'NumberOfPoints="[0-9]*"' "$out/$piece" | head -1 | tr -dc 0-9)
    sum=$((sum + n))
  done
  echo "$snapshot: $sum points in its pieces"
  [[ $sum -eq $total ]] || { echo "resume_runs: $snapshot holds $sum points, not $total"; exit 1; }
done
[[ "$last" == particles_00001.pvtp ]] || { echo "resume_runs: last snapshot $last"; exit 1; }
echo "resume_runs: 2 ranks then 3 give the serial run's checkpoint and series; snapshots whole"
