#!/usr/bin/env bash
# Side-by-side throughput of pdlee and LAMMPS peri/pmb on the same problems, on this machine, in one
# run: LAMMPS's in.peri.pmb (bench/lammps/in.peri.pmb.measured) at the three sizes of
# scenarios/compat/ (3,487 / 26,397 / 105,525 particles), 1 and 2 ranks/threads, against
#   - pdlee's LAMMPS-compatible scenario (the identical problem, number for number), and
#   - pdlee's own mode on the same cylinder (pd.failure: critical_stretch, pd.contact_rule: uniform).
# Each figure is the median of REPEATS runs of the whole run loop; ns per directed bond-step =
# loop time / (directed bonds x steps). Prints a markdown table.
#   bench/compare_lammps.sh [REPEATS]      default 3 (about 10 minutes); 1 for a quick look
#   CASES="3.5k" bench/compare_lammps.sh 7  only the sizes named (3.5k, 26k, 105k)
# Then: the 2-thread speed-up of each code (1 and 2 threads alternate within each repeat), from
# the medians and from the fastest runs. On a shared VM interference only ever slows a run down, so
# the fastest of the repeats is the code's own speed-up; the median is what a run typically sees.
# Last: the peak RSS of the one-thread / one-rank runs (GNU time, median), side by side. Every run
# goes to results/compare_lammps.csv, and bench/plot_compare.py draws results/compare_lammps.png.
# shellcheck disable=SC2086  # (the lists of numbers are split into arguments on purpose)
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-3}
CASES=${CASES:-3.5k 26k 105k}  # e.g. CASES=3.5k bench/compare_lammps.sh 7: one size, more repeats
command -v lmp >/dev/null || { echo "LAMMPS not found: scripts/install-deps --with-lammps"; exit 1; }
cmake --build build -j"$(nproc)" --target pdlee >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p results
csv=results/compare_lammps.csv  # every run (the picture's data)
echo "problem,code,threads,ns_per_bond_step,peak_rss_kb" >"$csv"
median() { /usr/bin/python3 -c "import statistics,sys; print(statistics.median(float(x) for x in sys.argv[1:]))" "$@"; }
best() { /usr/bin/python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }
speedup() {  # speedup STAT KEY: ns per bond-step, 1 thread over 2
  /usr/bin/python3 -c "print(f'{$($1 ${ns[${2}1]})/$($1 ${ns[${2}2]}):.2f}')"
}
# name  R  H  steps  pdlee scenario
cases=("3.5k 0.005 0.005 1000 scenarios/compat/lammps_peri_pmb.yaml"
       "26k 0.01 0.01 200 scenarios/compat/lammps_peri_pmb_26k.yaml"
       "105k 0.02 0.01 200 scenarios/compat/lammps_peri_pmb_105k.yaml")
echo "| problem | threads / ranks | LAMMPS ns/bond-step | pdlee compat ns/bond-step | ratio | pdlee own ns/bond-step | ratio |"
echo "|---|---|---|---|---|---|---|"
scaling=()
fastest=()
memory=()
for c in "${cases[@]}"; do
  read -r name R H N scen <<<"$c"
  [[ " $CASES " == *" $name "* ]] || continue
  declare -A ns=() rss=()
  # 1 and 2 threads alternate within each repeat, so that a slow spell of one core (common on a
  # shared machine) falls on both and the 2-against-1 ratios stay fair
  for _ in $(seq "$REPEATS"); do
    for threads in 1 2; do
      # (GNU time's peak RSS of mpirun is that of its largest descendant, the one rank at 1)
      ( cd "$tmp" && OMP_NUM_THREADS=1 /usr/bin/time -f %M -o rss mpirun --allow-run-as-root --oversubscribe -np "$threads" \
          lmp -in "$OLDPWD/bench/lammps/in.peri.pmb.measured" -var R "$R" -var H "$H" -var N "$N" -log lmp.log >/dev/null )
      rss[lmp$threads]+=" $(cat "$tmp/rss")"
      loop=$(awk '/^Loop time/{print $4}' "$tmp/lmp.log")
      bonds=$(awk '/total # of bonds/{print $NF}' "$tmp/lmp.log" | tail -1)
      ns[lmp$threads]+=" $(/usr/bin/python3 -c "print($loop * 1e9 / ($bonds * $N))")"
      echo "$name,lammps,$threads,${ns[lmp$threads]##* },$(cat "$tmp/rss")" >>"$csv"
      for mode in compat own; do
        extra=()
        [[ $mode == own ]] && extra=(--set pd.failure=critical_stretch --set pd.contact_rule=uniform)
        OMP_NUM_THREADS=$threads /usr/bin/time -f %M -o "$tmp/rss" build/pdlee run "$scen" -o "$tmp/pd" -q --no-images --threads "$threads" \
            --set output.snapshots=false --set output.timeseries_interval=100000 "${extra[@]}" \
            --set "time.end=$(/usr/bin/python3 -c "print($N*1e-7)")"
        ns[$mode$threads]+=" $(/usr/bin/python3 -c "import json; s=json.load(open('$tmp/pd/summary.json')); print(s['timing']['ns_per_bond_step'])")"
        rss[$mode$threads]+=" $(cat "$tmp/rss")"
        echo "$name,$mode,$threads,${ns[$mode$threads]##* },$(cat "$tmp/rss")" >>"$csv"
      done
    done
  done
  for threads in 1 2; do
    l=$(median ${ns[lmp$threads]}); p=$(median ${ns[compat$threads]}); o=$(median ${ns[own$threads]})
    /usr/bin/python3 -c "print(f'| {\"$name\"} ({$N} steps) | $threads | {$l:.2f} | {$p:.2f} | {$l/$p:.1f}x | {$o:.2f} | {$l/$o:.1f}x |')"
  done
  scaling+=("$name: LAMMPS $(speedup median lmp)x, compat $(speedup median compat)x, own $(speedup median own)x;")
  fastest+=("$name: LAMMPS $(speedup best lmp)x, compat $(speedup best compat)x, own $(speedup best own)x;")
  memory+=("$(/usr/bin/python3 -c "l, p, o = $(median ${rss[lmp1]}), $(median ${rss[compat1]}), $(median ${rss[own1]}); print(f'| $name | {l/1024:.1f} MB | {p/1024:.1f} MB ({p/l:.3f}) | {o/1024:.1f} MB ({o/l:.3f}) |')")")
  unset ns rss
done
echo
echo "2 threads/ranks against 1 (ratio of the medians): ${scaling[*]}"
echo "2 threads/ranks against 1 (ratio of the fastest of $REPEATS): ${fastest[*]}"
echo
echo "| problem | peak RSS, LAMMPS 1 rank | pdlee compat, 1 thread (of LAMMPS) | pdlee own, 1 thread (of LAMMPS) |"
echo "|---|---|---|---|"
printf '%s\n' "${memory[@]}"
/usr/bin/python3 bench/plot_compare.py "$csv" results/compare_lammps.png
echo
echo "Every run: $csv; picture: results/compare_lammps.png"
