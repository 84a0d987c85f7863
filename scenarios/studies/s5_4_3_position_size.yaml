# Section 5.4.3 of the seed paper, its closing remark: "when employing an impactor size (e.g.
# diameter D <= 1 mm) significantly smaller than the geometry of the leading edge, we have observed
# that the impact position has minimal influence on both the magnitude of the impact force and the
# amount of mass removed" (no figure). Grains of 0.5, 1 and 2 mm at 70 m/s, normal to the surface
# (90 deg) and at 45 deg, on the apex and 5 mm of arc beside it (as s5_4_3_position.yaml), with the
# replication set only, 1000 us. The plots put the two positions on one plot against the size.
study:
  name: s5_4_3_position_size
  description: Does the impact position matter less for small grains? Section 5.4.3's remark
  scenario: ../blade/leading_edge_sand_impact.yaml
  set:
    time.end: 1000 us
    output.snapshots: false
    time.stop_when: settled      # stop once the impact is over (docs/studies.md: what it changes against the full time)
    impactors[0].aim.line: across
    output.images:             # as s5_4_3_position.yaml: its 2 mm cases are copied from there
      - {field: damage, view: top, zoom_center: [2.5 mm, 18 mm, 20 mm], zoom_size: 18 mm, show_impactors: false, name: damage_top}
      - {field: damage, section_point: [0, 0, 20 mm], section_normal: [0, 0, 1], zoom_center: [2.5 mm, 16 mm, 20 mm], zoom_size: 14 mm, name: damage_section}
  axes:
    - name: size
      key: impactors[0].diameter
      values: [0.5 mm, 1 mm, 2 mm]
      label: particle diameter
      unit: mm
    - name: position
      key: impactors[0].aim.offset
      label: impact position
      values: {apex: 0 mm, side: 5 mm}
    - name: angle
      key: impactors[0].aim.angle
      values: [45 deg, 90 deg]
      label: impact angle
      unit: deg
  plot: {x: size, series: [position], panels: angle}
  figures:
    - {y: mass_removed, unit: mg, label: total mass loss}
    - {y: peak_contact_force, unit: N, label: peak impact force of the grain}
    - {y: damaged_particles, label: damaged particles}
  pictures: [damage_top]
