#!/usr/bin/env bash
# The full section 5.1 blade case (scenarios/blade/leading_edge_sand_impact.yaml: 157,120 PD
# particles of 0.5 mm, a 2 mm sand grain at 70 m/s, run to 400 us) in both time-step modes: the
# paper's fixed 1e-8 s step and the contact-aware step. Prints wall time, steps, steps per second, ns per directed bond-step and
# peak RSS (GNU time) as a markdown table, and the run's physics checks (broken bonds, damaged
# particles, restitution), which must not move between versions.
#   bench/blade_section51.sh [THREADS] [END]     defaults: 2 threads, 400us (about 5 minutes)
# Each run writes to results/bench-section51-<mode>/ (summary.json, timeseries.csv).
set -euo pipefail
cd "$(dirname "$0")/.."
THREADS=${1:-2}
END=${2:-400us}
cmake --build build -j"$(nproc)" --target pdlee >/dev/null
mkdir -p results
echo "| time step | threads | steps | wall | steps/s | ns per bond-step | peak RSS | broken bonds | damaged | restitution |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for mode in paper contact_aware; do
  out="results/bench-section51-$mode"
  rm -rf "$out"
  OMP_NUM_THREADS=$THREADS /usr/bin/time -f "%e %M" -o "$out.time" build/pdlee run scenarios/blade/leading_edge_sand_impact.yaml \
      -o "$out" -q --no-images --threads "$THREADS" --set output.snapshots=false --set "time.end=$END" \
      --set "time.adaptive=$mode"
  read -r wall rss <"$out.time"
  /usr/bin/python3 - "$out/summary.json" "$mode" "$THREADS" "$wall" "$rss" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
mode, threads, wall, rss = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
steps = s["derived"]["steps_run"]
imp = s.get("impactors") or [{}]
rest = imp[0].get("restitution", float("nan")) if isinstance(imp, list) else float("nan")
m = s["metrics"]
print(f"| {mode} | {threads} | {steps} | {int(wall // 60)} min {wall % 60:.1f} s | {steps / s['timing']['loop_s']:.1f} "
      f"| {s['timing']['ns_per_bond_step']:.3f} | {rss / 1024:.0f} MB | {m['broken_bonds']} | {m['damaged_particles']} | {rest:.5f} |")
PY
done
