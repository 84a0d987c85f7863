# Benchmark size of scenarios/compat/lammps_peri_pmb.yaml (LAMMPS: bench/lammps/in.peri.pmb.measured
# -var R 0.020 -var H 0.010): LAMMPS's examples/peri/in.peri.pmb in pdlee's SI units (issue 3) with a
# larger glass cylinder, radius 20 mm, y from -10 mm to 0 (105,525 particles on LAMMPS's
# `lattice sc 0.0005`), struck by the same rigid spherical indenter (fix indent 1e17 sphere,
# R = 1.5 mm) moving down at 100 m/s; peri/pmb with c = 1.6863e22, delta = 0.0015001 m,
# s00 = 5e-4, alpha = 0.25, density 2200, dt = 1e-7 s. 200 steps (20 us) for the timings of
# bench/compare_lammps.sh and docs/performance.md. The damage counts LAMMPS reports
# at step 1000 are those of the 5 mm example (lammps_peri_pmb.yaml), not of this size.
name: lammps_peri_pmb_105k
materials:
  glass:
    density: 2200 kg/m^3
    youngs_modulus: 22.35 GPa      # K = 14.9 GPa at nu = 1/4; only reported, c is given
    poisson_ratio: 0.25
    micromodulus: 1.6863e22 N/m^6
    critical_stretch: 5e-4         # s00
    alpha: 0.25
target:
  shape: {type: cylinder, center: [0, -10 mm, 0], radius: 20 mm, height: 10 mm, axis: y}
  spacing: 0.5 mm
  lattice_origin: [0, 0, 0]
  horizon: 1.5001 mm
  material: glass
indenters:
  - {center: [0, 1.55 mm, 0], velocity: [0, -100 m/s, 0], radius: 1.5 mm, stiffness: 1e17}
pd:
  failure: lammps
  compression: elastic
  partial_volume: linear
  contact_rule: lammps
  contact_stiffness: 15
time:
  end: 20 us                       # 200 steps (benchmark)
  step: 1e-7 s
output:
  interval: 0
  timeseries_interval: 50
  images:
    - {field: damage, view: iso}

# LAMMPS computes its per-atom stress on output steps only; so does pdlee here (docs/performance.md)
metrics: {peaks: rows}
