#!/usr/bin/env bash
# Side-by-side throughput of pdlee and LAMMPS peri/pmb on the same problem (LAMMPS's in.peri.pmb
# scaled by R and H; pdlee's LAMMPS-compatible scenario, which reproduces it), on this machine, in
# one run. Prints ns per directed bond-step for each and the ratio.
#   bench/compare_lammps.sh [R_m H_m STEPS]   default: 0.01 0.01 200 (about 26k particles)
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-0.01}; H=${2:-0.01}; N=${3:-200}
command -v lmp >/dev/null || { echo "LAMMPS not found: scripts/install-deps --with-lammps"; exit 1; }
cmake --build build -j"$(nproc)" --target pdlee >/dev/null
tmp=$(mktemp -d)
for threads in 1 2; do
  # LAMMPS: MPI ranks, one OpenMP thread each; "Pair" time covers the bond and contact loops.
  ( cd "$tmp" && OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np $threads \
      lmp -in "$OLDPWD/bench/lammps/in.peri.pmb.measured" -var R $R -var H $H -var N $N -log lmp_$threads.log >/dev/null )
  lmp_pair=$(awk '/^Pair  /{print $3}' "$tmp/lmp_$threads.log")
  lmp_loop=$(awk '/^Loop time/{print $4}' "$tmp/lmp_$threads.log")
  bonds=$(awk '/total # of bonds/{print $NF}' "$tmp/lmp_$threads.log" | tail -1)
  # pdlee on the same problem for the same number of steps
  OMP_NUM_THREADS=$threads build/pdlee run scenarios/compat/lammps_peri_pmb.yaml -o "$tmp/pd_$threads" -q --no-images --threads $threads \
      --set output.snapshots=false --set output.timeseries_interval=100000 \
      --set "target.shape.radius=$R" --set "target.shape.height=$H" --set "target.shape.center=[0, -$H, 0]" \
      --set "time.end=$(/usr/bin/python3 -c "print($N*1e-7)")"
  read -r pd_loop pd_bonds pd_steps < <(/usr/bin/python3 -c "
import json; s=json.load(open('$tmp/pd_$threads/summary.json')); print(s['timing']['loop_s'], s['bonds'], s['derived']['steps_run'])")
  /usr/bin/python3 - <<PY
lmp_ns = $lmp_loop * 1e9 / ($bonds * $N)
pd_ns = $pd_loop * 1e9 / ($pd_bonds * $pd_steps)
print(f"threads/ranks {$threads}: LAMMPS {$bonds} bonds, loop {$lmp_loop:.2f} s = {lmp_ns:.2f} ns/bond-step | "
      f"pdlee {$pd_bonds} bonds, loop {$pd_loop:.2f} s = {pd_ns:.2f} ns/bond-step | ratio {lmp_ns/pd_ns:.1f}x")
PY
done
rm -rf "$tmp"
