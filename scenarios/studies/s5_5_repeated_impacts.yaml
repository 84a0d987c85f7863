# Section 5.5 of the seed paper, "Multiple particle impacts" (Figs. 28-29): five 2 mm sand grains
# at 60 m/s, 45 deg to the surface along the span, one after another on the apex of the section-5.1
# leading edge (scenarios/blade/leading_edge_repeated_impacts.yaml: Table 3 layers, 0.5 mm
# particles; the paper's 1e-8 s step cap in contact is relaxed here, below). Each case is one run
# of all five impacts; its summary.json `impacts` gives the state after each (impacts.csv: one row
# per case and impact), which the figures plot against the number of impacts, as Fig. 29 does.
#
# Not given by the paper, chosen here (the scenario's comments, docs/studies-repeated-impacts.md):
# - fracture: both named parameter sets, as the `set` axis (the paper gives no fracture energies);
# - "45 deg relative to the blade length": the line of impact along the span (aim.line: along);
# - 100 us between the grains: one impact's damage has settled (99.9% of its broken bonds within
#   50 us at 0.5 mm) before the next arrives; 100 us after the fifth. The grains can still meet:
#   with the replication set the second and later ones stay in the crater and the next ones strike
#   them there;
# - the step in contact (below);
# - "after impact k": the state as grain k + 1 first touches the target (the end of the run for
#   the fifth);
# - the metrics: mass with damage > 0.8 and Table 3's sphere masses (Fig. 29a), the mean
#   displacement of the free particles (Fig. 29b; fragments included, whose flight makes most of
#   its growth: docs/studies-repeated-impacts.md), the crater depth and the broken bonds
#   (Fig. 28's damage), the largest contact force of each grain (the conclusions: "the force of
#   the impact increases as ... the number of impacts increase").
study:
  name: s5_5_repeated_impacts
  description: Multiple particle impacts, section 5.5 (Figs. 28-29)
  scenario: ../blade/leading_edge_repeated_impacts.yaml
  set:
    output.snapshots: false
    # the step in contact from the contact limit (0.8 x the stable step, 78 ns, at 0.5 mm) rather
    # than the paper's 1e-8 s cap: 6,401 steps instead of some 50,000 for the replication case,
    # whose grains stay in contact in the crater (the scenario's comments)
    time.max_step: 1 us
    time.steps_per_contact: 25
  axes:
    - name: set
      key: include
      label: parameter set
      values: {replication: ../blade/parameters/paper_replication.yaml, literature: ../blade/parameters/literature.yaml}
  plot: {x: impact, panels: set}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss, paper: Fig. 29a, trend: increasing}
    - {y: mean_displacement_free, unit: um, label: mean displacement, paper: Fig. 29b, trend: increasing}
    - {y: broken_bonds, label: broken bonds, paper: Fig. 28, trend: increasing}
    - {y: crater_depth, unit: mm, label: crater depth, paper: Fig. 28}
    - {y: peak_contact_force, unit: N, label: largest contact force of the grain, paper: section 6}
    - {y: peak_von_mises_per_particle, unit: MPa, label: max stress per particle (since the impact before)}
  pictures: [damage_top_after_each_impact, damage_section_after_each_impact]
