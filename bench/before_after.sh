#!/usr/bin/env bash
# Two pdlee binaries side by side on the same problems, alternating run by run (a refactor that must
# not cost speed: issue 14). Cases: LAMMPS's in.peri.pmb cylinder (3.5k particles, 1000 steps) in the
# LAMMPS-compatible and pdlee's own mode, 1 and 2 threads, and the default blade run (section 5.1,
# contact-aware step, 2 threads). Each figure: the run loop (summary.json timing.loop_s), min and
# median of REPEATS alternating pairs; ratio = new / old of the minima (interference on a shared VM
# only ever slows a run down).
#   bench/before_after.sh OLD_BINARY NEW_BINARY [REPEATS]     default 5
#   BLADE=FILE.yaml ...   the blade scenario to use (one both binaries read; default the shipped one)
set -euo pipefail
cd "$(dirname "$0")/.."
OLD=$1 NEW=$2 REPEATS=${3:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OMP_WAIT_POLICY=active
loop() {  # loop BINARY THREADS SCENARIO [--set ...]: the run loop's seconds
  local bin=$1 th=$2 sc=$3
  shift 3
  rm -rf "$tmp/out"
  "$bin" run "$sc" -o "$tmp/out" --threads "$th" --quiet --no-images --progress none \
    --set output.snapshots=false "$@" >/dev/null || { echo "$bin run $sc failed" >&2; exit 1; }
  /usr/bin/python3 -c "import json; print(json.load(open('$tmp/out/summary.json'))['timing']['loop_s'])"
}
stats() { /usr/bin/python3 -c "import statistics,sys; v=[float(x) for x in sys.argv[1:]]; print(f'{min(v):.4f} {statistics.median(v):.4f}')" "$@"; }
own=(--set pd.failure=critical_stretch --set pd.contact_rule=uniform)
echo "| case | threads | old min / median (s) | new min / median (s) | new / old (min) |"
echo "|---|---|---|---|---|"
run_case() {  # run_case NAME THREADS SCENARIO [--set ...]
  local name=$1 th=$2 sc=$3
  shift 3
  local o=() n=()
  for ((r = 0; r < REPEATS; ++r)); do
    o+=("$(loop "$OLD" "$th" "$sc" "$@")")
    n+=("$(loop "$NEW" "$th" "$sc" "$@")")
  done
  read -r omin omed <<<"$(stats "${o[@]}")"
  read -r nmin nmed <<<"$(stats "${n[@]}")"
  echo "| $name | $th | $omin / $omed | $nmin / $nmed | $(/usr/bin/python3 -c "print(f'{$nmin/$omin:.3f}')") |"
}
for th in 1 2; do
  run_case "3.5k compat" "$th" scenarios/compat/lammps_peri_pmb.yaml
  run_case "3.5k own" "$th" scenarios/compat/lammps_peri_pmb.yaml "${own[@]}"
done
run_case "blade 5.1" 2 "${BLADE:-scenarios/blade/leading_edge_sand_impact.yaml}"
