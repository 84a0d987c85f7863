# Section 3.2 of the seed paper: erosion rate of a brittle block (Figs. 5-6; docs/studies-erosion-rate.md).
#
# A sphere of R = 0.2 mm (Table 2: E 70 GPa, nu 0.3, rho 2680; m = 8.98e-8 kg) strikes the top face
# of a 5 x 5 x 4 mm cuboid (Table 2: E 50 GPa, nu 0.3, rho 2600) at 45 deg and 55 m/s (Fig. 5);
# PD particles of D = 0.1 mm (100,000 of them), horizon 0.3 mm (3 dx). The erosion rate of Fig. 6 is
# the mass of the particles with damage > 0.8 over the sphere's mass: summary.json
# metrics.erosion_ratio (mass_removed / the grains' mass).
#
# What the paper does not give, and what is chosen here (docs/studies-erosion-rate.md measures each):
#  * The critical stretch. The paper's "stretch constant s0 = 0.1 mm" has a length's unit, which a
#    stretch has not; read literally as 0.1 it means G_c = 2.0e5 J/m^2 and nothing breaks at these
#    speeds (measured). The reading taken: 0.1 %, s_c = 1e-3, the printed digits with a percent sign
#    for "mm": G_c = 19.9 J/m^2 with this lattice's c (`pdlee check`), a brittle ceramic's (soda-lime
#    glass 7-10, alumina 20-40 J/m^2). The alternatives (5e-4 of LAMMPS's examples and the blade's
#    paper-replication set, 7.1e-4 from a glass-like G_c of 10 J/m^2, 2e-3, 0.1): the sensitivity
#    table (at 120 m/s ER is 0.17 with 1e-3, 0.46 with 7.1e-4, 0.72 with 5e-4).
#  * Boundaries. The block is a specimen on a holder: its bottom is clamped one horizon deep; its
#    sides and bottom carry 1 mm absorbing layers, as the blade's cut faces do, so that the stress
#    waves (c_p = 4.4 km/s: back from a side in 1.1 us, from the bottom in 1.8 us, while the crater
#    still forms) neither come back into the impact zone nor break bonds at the faces. The free top
#    face is the impacted one; the 3 x 3 mm middle of it is outside every layer. (Measured: a free
#    block removes the same particles at 55 and 120 m/s; the layers are a safeguard.)
#  * Contact: the blade's (e = 0.5 per grain-particle pair, friction 0.3); the paper's fixed step cap
#    1e-8 s while the grain is in or near contact (the Hertz contact lasts ~0.7 us, ~70 steps).
#  * The aim point: the top of a particle near the middle of the face, [2.45, 2.45, 4] mm, the
#    grain's tangential velocity along +x (aim.direction's default on the +z face). With 1 to 48
#    particles removed the aim point matters: the corner between four particles, [2.5, 2.5, 4] mm,
#    removes up to twice as many (the study runs both).
#  * The run length: the removed mass settles by 1.8 us at 55 m/s, 4.0 us at 200 m/s, 5.4 us in the
#    slowest case measured (s_c = 7.1e-4 at 120 m/s); 8 us.
# One run: about a minute on 2 threads (loop ~45 s). The velocity sweep:
# scenarios/studies/s3_2_erosion_rate.yaml, fitted by tools/erosion_fit.py.
name: erosion_rate
description: Section 3.2 erosion rate, R = 0.2 mm sphere at 45 deg and 55 m/s onto a 5 x 5 x 4 mm block (Figs. 5-6)

materials:
  block: {density: 2600 kg/m^3, youngs_modulus: 50 GPa, poisson_ratio: 0.3, critical_stretch: 1e-3}
  grain: {density: 2680 kg/m^3, youngs_modulus: 70 GPa, poisson_ratio: 0.3}

target:
  shape: {type: box, min: [0, 0, 0], max: [5 mm, 5 mm, 4 mm]}   # the top face z = 4 mm is struck
  spacing: 0.1 mm               # the paper's PD particle diameter D
  horizon: 3.0001 dx            # 0.3 mm
  material: block
  boundary:
    - type: clamped             # the specimen's base, one horizon deep
      region: {type: box, min: [-1 mm, -1 mm, -1 mm], max: [6 mm, 6 mm, 0.3 mm]}
    - {type: absorbing, point: [0, 0, 0], normal: [1, 0, 0], thickness: 1 mm}
    - {type: absorbing, point: [5 mm, 0, 0], normal: [-1, 0, 0], thickness: 1 mm}
    - {type: absorbing, point: [0, 0, 0], normal: [0, 1, 0], thickness: 1 mm}
    - {type: absorbing, point: [0, 5 mm, 0], normal: [0, -1, 0], thickness: 1 mm}
    - {type: absorbing, point: [0, 0, 0], normal: [0, 0, 1], thickness: 1 mm}

impactors:
  # 45 deg to the top face (Fig. 5), first contact 20 um / (55 m/s sin 45) = 0.51 us after the start
  - material: grain
    diameter: 0.4 mm
    aim: {point: [2.45 mm, 2.45 mm, 4 mm], angle: 45 deg, speed: 55 m/s, gap: 20 um}

contact: {restitution: 0.5, restitution_of: pair, friction: 0.3}

time:
  end: 8 us
  max_step: 1e-8 s              # the paper's cap, while the grain is in or near contact
  adaptive: contact_aware       # 0.8 x the PD stable step (1.6e-8 s) otherwise

output:
  snapshots: false
  images:
    - {field: damage, view: front, zoom_center: [2.5 mm, 2.45 mm, 4 mm], zoom_size: 1.5 mm, name: damage_top}   # from +z, onto the struck face
    - {field: damage, section_point: [0, 2.45 mm, 0], section_normal: [0, 1, 0], zoom_center: [2.5 mm, 2.45 mm, 3.5 mm], zoom_size: 1.5 mm, name: damage_section}

metrics:
  damage_threshold: 0.8         # section 3.2: "material points with damage index > 0.8"
  mass: particle                # rho dx^3 (the block's own mass); Table 3's rho pi/6 dx^3 would scale ER by 0.524
