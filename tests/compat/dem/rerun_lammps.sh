#!/usr/bin/env bash
# Reruns LAMMPS (29Sep2021 update 2, Debian 20220106) on in.dem.collision for the 6 stored two-sphere cases
# and rewrites lammps_dem_collisions.csv (one row per case, columns in README.md).
set -euo pipefail
cd "$(dirname "$0")"
here=$(pwd)
command -v lmp >/dev/null || { echo "LAMMPS not found: scripts/install-deps --with-lammps"; exit 1; }
py=/usr/bin/python3; [ -x "$py" ] || py=python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
files=()
for e in 1.0 0.5; do
  for vt in 0.0 0.5 3.0; do        # vn = 1 m/s, so vt is also the ratio vt/vn
    tag="e${e}_vt${vt}"
    (cd "$tmp" && OMP_NUM_THREADS=1 lmp -in "$here/in.dem.collision" -log "lmp.$tag.log" -screen none \
       -var tag "$tag" -var coef "$e" -var vn 1.0 -var vt "$vt" -var mu 0.5 -var xgt 1.0 -var dt 1.0e-9)
    files+=("$tmp/dem.$tag.dat")
  done
done
"$py" ../../../tools/lammps_dem_extract.py lammps_dem_collisions.csv "${files[@]}"
echo "wrote $here/lammps_dem_collisions.csv"
