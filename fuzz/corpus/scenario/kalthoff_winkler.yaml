# Kalthoff-Winkler dynamic fracture benchmark (validation.md section C; docs/validation-kalthoff.md).
#
# A 200 x 100 x 9 mm maraging-steel plate with two parallel edge notches is struck on the edge
# between the notches. At 32 m/s the cracks run brittle from each notch tip at about 70 deg to
# the notch line (Kalthoff & Winkler); bond-based PD reproductions report 65-70 deg. Set-up as in
# the Peridynamics.jl tutorial tutorial_kalthoff-winkler_dynfrac.jl: bond-based PMB, E = 191 GPa,
# rho = 8000 kg/m^3, nu = 1/4, G_c = 22170 J/m^2, delta = 4.015 dx, velocity Verlet, safety 0.8.
#
# Coordinates (mm): plate x in [-100, 100], y in [0, 100], z in [0, 9]. The impacted edge is
# y = 0. The notches are the planes x = -25 and x = +25 for 0 <= y <= 50 (through the thickness;
# no bond crossing them is created), so the tips are at (+-25, 50). The impact is a velocity
# boundary condition v_y = +32 m/s (x and z move freely) on the particles of the edge segment
# between the notches: |x| <= 25 mm, y <= 2.8 mm (two particle rows at 1.5 mm, three at 1 mm).
#
# This file is the coarse, CI-sized case: dx = 1.5 mm (133 x 67 x 6 = 53,466 particles, 9.9e6
# directed bonds, 226 steps; ~4 s solver loop, ~10 s wall on 2 threads). The end time, 55 us,
# lets the cracks grow ~50 mm from the tips (they start at ~20 us and run at 1.5-1.9 km/s,
# 0.55-0.7 of the Rayleigh speed) while staying ~20 mm short of the plate edges, which they
# reach at ~80-90 us. Measured (docs/validation-kalthoff.md, damage > 0.35): 65 deg at 1.5 mm,
# 62 deg at 1 mm, i.e. below 70 +- 5, so no ctest runs it yet.
# Measure the crack angles with (the tool's --out is the run folder, default a temporary one; its
# --plot, default docs/images/kalthoff_winkler.png, the damage map: 'none' leaves that file alone)
#   /usr/bin/python3 tools/kalthoff_winkler.py --pdlee build/pdlee --threads 2 [--check]
# The finer documented case (180,000 particles, 329 steps, ~50 s on 2 threads):
#   /usr/bin/python3 tools/kalthoff_winkler.py --pdlee build/pdlee --threads 2 \
#       --set target.spacing=1mm --set output.interval=30 \
#       --out results/kalthoff_winkler_1mm --plot docs/images/kalthoff_winkler_1mm.png
# or run it alone (pdlee's own option is -o/--output):
#   build/pdlee run scenarios/validation/kalthoff_winkler.yaml --threads 2 --set target.spacing=1mm \
#       --set output.interval=30 -o results/kalthoff_winkler_1mm
# (the notch and impact regions are in lengths, not spacings: they need no change).
name: kalthoff_winkler
description: Kalthoff-Winkler plate, two edge notches, edge between them driven at 32 m/s (validation.md C)

materials:
  maraging_steel: {density: 8000 kg/m^3, youngs_modulus: 191 GPa, poisson_ratio: 0.25, fracture_energy: 22170 J/m^2}

target:
  shape: {type: box, min: [-100 mm, 0, 0], max: [100 mm, 100 mm, 9 mm]}
  spacing: 1.5 mm
  horizon: 4.015 dx
  material: maraging_steel
  precracks:                    # the two notches, 50 mm long from the impacted edge y = 0
    - {normal: x, at: -25 mm, min: [0, -1 mm, -1 mm], max: [0, 50 mm, 10 mm]}
    - {normal: x, at: 25 mm,  min: [0, -1 mm, -1 mm], max: [0, 50 mm, 10 mm]}
  boundary:                     # the impact: edge segment between the notches at +32 m/s
    - type: velocity
      region: {type: box, min: [-25 mm, -1 mm, -1 mm], max: [25 mm, 2.8 mm, 10 mm]}   # two rows at 1.5 mm
      velocity: [0, 32 m/s, 0]
      components: [y]           # as the reference: only v_y is prescribed, x and z move freely

pd:
  micromodulus: paper           # = bulk at nu = 1/4
  surface_correction: energy    # as the Peridynamics.jl reference

time:
  end: 55 us
  safety: 0.8

output:
  interval: 20                  # 13 snapshots: the crack length history gives the crack speed
  images:
    - {field: damage, view: front, name: damage_plate}   # front looks along -z: the plate plane
