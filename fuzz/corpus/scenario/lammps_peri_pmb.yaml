# LAMMPS's examples/peri/in.peri.pmb in pdlee's SI units (issue 3): a glass
# cylinder (radius 5 mm, y from -5 mm to 0) on LAMMPS's `lattice sc 0.0005`, struck by a rigid
# spherical indenter (fix indent 1e17 sphere, R = 1.5 mm) moving down at 100 m/s; peri/pmb with
# c = 1.6863e22, delta = 0.0015001 m, s00 = 5e-4, alpha = 0.25, density 2200, dt = 1e-7 s.
# LAMMPS stores density in the mass slot and works in force densities; here masses are
# rho V and forces are force density x V (V = dx^3 = 1.25e-10 m^3, the example's `set volume`).
# LAMMPS at step 1000: 3,367 / 1,159 / 979 particles with damage > 0 / > 0.5 / > 0.8.
name: lammps_peri_pmb
materials:
  glass:
    density: 2200 kg/m^3
    youngs_modulus: 22.35 GPa      # K = 14.9 GPa at nu = 1/4; only reported, c is given
    poisson_ratio: 0.25
    micromodulus: 1.6863e22 N/m^6
    critical_stretch: 5e-4         # s00
    alpha: 0.25
target:
  shape: {type: cylinder, center: [0, -5 mm, 0], radius: 5 mm, height: 5 mm, axis: y}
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
  end: 100 us                      # 1000 steps
  step: 1e-7 s
output:
  interval: 100                    # snapshots every 100 steps: damage counts at 500, 700, 1000
  timeseries_interval: 5
  images:
    - {field: damage, view: iso}

# LAMMPS computes its per-atom stress on output steps only; so does pdlee here (docs/performance.md)
metrics: {peaks: rows}
