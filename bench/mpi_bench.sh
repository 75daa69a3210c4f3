#!/usr/bin/env bash
# P = 2 ranks x 1 thread against P = 1 x 2 threads (docs/performance.md "MPI"):
#   bash bench/mpi_bench.sh [rounds] [2d steps] [3d steps]
# The paper's dam break (2D, 46,000 particles) and the 3D dam break at d0 = 0.04 m (1.09 million
# fluid particles), each configuration run `rounds` times, interleaved, from t = 0; prints the
# median ms per step (tau_tot / steps) and, for the MPI runs, the median split per rank: pair loop,
# search, halo exchange, migration, and the imbalance (max - min of the ranks' tau_tot).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3} steps2=${2:-1000} steps3=${3:-10}
sphns=build/default/apps/sphns/sphns
out=${TMPDIR:-/tmp}/sphns_mpi_bench
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
common=(--set output.vtk=false --set output.checkpoint=false --set 'output.progress="off"')
run_case() {  # name dim steps mode round
  local name=$1 dim=$2 steps=$3 mode=$4 round=$5
  local dir="$out/${name}_${mode}_$round"
  local args=("${common[@]}" --set case.dimension="$dim" --set time.end="$(awk "BEGIN{print $steps*1e-4}")"
              --set output.interval=1 --set "output.directory=\"$dir\"")
  rm -rf "$dir"
  if [[ $mode == serial ]]; then
    OMP_NUM_THREADS=2 "$sphns" run "${args[@]}" --set threads=2 >/dev/null 2>&1
  else
    OMP_NUM_THREADS=1 mpirun -np 2 --bind-to none "$sphns" run "${args[@]}" --set threads=1 >/dev/null 2>&1
  fi
}
for round in $(seq "$rounds"); do
  for mode in serial mpi; do
    run_case 2d 2 "$steps2" "$mode" "$round"
    run_case 3d 3 "$steps3" "$mode" "$round"
  done
done
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import json, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
def load(name, mode):
    return [json.load(open(f"{out}/{name}_{mode}_{r}/summary.json")) for r in range(1, rounds + 1)]
print("| case | P x threads | ms/step (median) | ratio to 1 x 2 |")
print("| --- | --- | --- | --- |")
split = {}
for name in ("2d", "3d"):
    serial = statistics.median(j["ms_per_step"] for j in load(name, "serial"))
    runs = load(name, "mpi")
    mpi = statistics.median(j["ms_per_step"] for j in runs)
    print(f"| {name} ({runs[0]['particles']['fluid']} fluid) | 1 x 2 | {serial:.2f} | 1 |")
    print(f"| {name} | 2 x 1 | {mpi:.2f} | {mpi / serial:.3f} |")
    split[name] = runs
print()
print("| case | rank | owned | ghosts | pair loop | search | halo | migration | imbalance |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for name, runs in split.items():
    steps = runs[0]["steps"]
    for r in range(len(runs[0]["ranks"])):
        med = lambda key: statistics.median(j["ranks"][r][key] for j in runs)
        tot = med("tau_tot")
        imb = statistics.median(max(x["tau_tot"] for x in j["ranks"]) - min(x["tau_tot"] for x in j["ranks"]) for j in runs)
        share = lambda key: f"{1e3 * med(key) / steps:.2f} ms ({100 * med(key) / tot:.1f}%)"
        rk = runs[0]["ranks"][r]
        print(f"| {name} | {r} | {rk['owned']} | {rk['ghosts']} | {share('pair_loop_seconds')} | "
              f"{share('tau_s')} | {share('halo_seconds')} | {share('migration_seconds')} | "
              f"{1e3 * imb / steps:.2f} ms |")
PY
