# Section 3.2 of the seed paper, "Erosion rate" (Figs. 5-6): the erosion rate of a brittle block
# against impact velocity. scenarios/validation/erosion_rate.yaml (Table 2 materials; a 5 x 5 x 4 mm
# block of 0.1 mm particles, horizon 0.3 mm; an R = 0.2 mm sphere at 45 deg to the top face) run at
# 20-200 m/s; the paper's Fig. 6 shows ER(v) against FEM results of its reference [59] without the
# velocities in the text (Fig. 5: 55 m/s).
#
# Not given by the paper, chosen in the scenario (docs/studies-erosion-rate.md measures each):
# - the critical stretch: the paper's "s0 = 0.1 mm" read as 0.1 %, s_c = 1e-3 (G_c = 19.9 J/m^2);
# - the block's bottom clamped one horizon deep, 1 mm absorbing layers on its sides and bottom;
# - contact e = 0.5 per pair, friction 0.3; the tangential velocity along +x; 8 us (the removed
#   mass settles by 4 us at 200 m/s, by 5.4 us in the slowest case measured);
# - ER = mass of the particles with damage > 0.8 (rho dx^3 each) / the sphere's mass
#   (metrics.erosion_ratio): one particle is 0.029.
# And here: two aim points 0.07 mm apart, the top of a particle and the corner between four. At this
# resolution (1 to 48 particles removed) the aim point alone changes ER by up to a factor 2
# (40 m/s: 1 particle against 0; 70 m/s: 2 against 4), so the fit takes their mean.
# The fit ER = k v^n above the threshold (the aim points averaged):
#   tools/erosion_fit.py results/studies/s3_2_erosion_rate --plot docs/images/studies/s3_2_erosion_rate_fit.png
study:
  name: s3_2_erosion_rate
  description: Erosion rate against impact velocity, section 3.2 (Figs. 5-6)
  scenario: ../validation/erosion_rate.yaml
  set:
    output.snapshots: false
  axes:
    - name: speed
      key: impactors[0].aim.speed
      values: [20 m/s, 30 m/s, 40 m/s, 55 m/s, 70 m/s, 85 m/s, 100 m/s, 120 m/s, 150 m/s, 200 m/s]
      label: impact velocity
      unit: m/s
    - name: aim
      label: aim point
      variants:
        particle:                                       # the top of a particle (the scenario's)
          impactors[0].aim.point: [2.45 mm, 2.45 mm, 4 mm]
        between:                                        # the corner between four particles
          impactors[0].aim.point: [2.5 mm, 2.5 mm, 4 mm]
  plot: {x: speed, series: [aim]}
  figures:
    - {y: erosion_ratio, label: erosion rate (mass removed / grain mass), paper: Fig. 6, trend: increasing}
    - {y: mass_removed, unit: ug, label: mass removed, paper: Fig. 6, trend: increasing}
    - {y: broken_bonds, label: broken bonds}
  pictures: [damage_top, damage_section]
