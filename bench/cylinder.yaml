# Benchmark body matching LAMMPS's examples/peri/in.peri.pmb in size and PD constants: a
# cylinder along y (radius 5 mm, y from -5 mm to 0), sc lattice 0.5 mm, horizon 3.0002 dx,
# c = 1.6863e22 N/m^6, s_c = 5e-4, density 2200, dt = 1e-7 s. Scale with --set (see
# bench/compare_lammps.sh); the lattice gives LAMMPS's counts exactly (3,487 particles,
# 335,966 directed bonds for the example). Until the LAMMPS-compatible mode (issue 3) exists, the indenter is
# replaced by an initial velocity of the top cap, so the bond and contact work per step is alike.
name: bench_cylinder
materials:
  glass: {density: 2200, youngs_modulus: 22.35 GPa, poisson_ratio: 0.25, micromodulus: 1.6863e22, critical_stretch: 5e-4}
target:
  shape: {type: cylinder, center: [0, -5 mm, 0], radius: 5 mm, height: 5 mm, axis: y}
  spacing: 0.5 mm
  lattice_origin: [0, 0, 0]     # LAMMPS's lattice: points at whole multiples of the spacing
  horizon: 3.0002 dx
  material: glass
  initial_velocity:
    - {type: uniform, region: {type: sphere, center: [0, 0, 0], radius: 1.5 mm}, velocity: [0, -100 m/s, 0]}
pd: {compression: elastic}
time: {end: 1e-4, step: 1e-7}
output: {snapshots: false, timeseries_interval: 1000000}
