#!/usr/bin/env bash
# Reruns LAMMPS on the example deck (thermo every 5 steps) and rewrites the stored numbers.
set -euo pipefail
cd "$(dirname "$0")"
command -v lmp >/dev/null || { echo "LAMMPS not found: scripts/install-deps --with-lammps"; exit 1; }
tmp=$(mktemp -d)
(cd "$tmp" && OMP_NUM_THREADS=1 lmp -in "$OLDPWD/in.peri.pmb.thermo5" -log lmp.log >/dev/null)
awk '/^ *Step/{f=1;print "step,atoms,ke,pe,f_indent_energy,f_indent_fx,f_indent_fy,f_indent_fz,damaged,damage_gt_05,damage_gt_08";next}
     /^Loop/{f=0} f{gsub(/^ +/,""); gsub(/ +$/,""); gsub(/ +/,","); print}' "$tmp/lmp.log" > lammps_peri_pmb_thermo5.csv
rm -rf "$tmp"
echo "wrote $(pwd)/lammps_peri_pmb_thermo5.csv"
