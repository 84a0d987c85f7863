# The literature parameter set for the blade laminate (shared/reference/physics/materials.md): the
# paper's Table 3 elastic data with fracture energies from the literature (gelcoat 150 J/m^2, CSM
# and glass/epoxy 1 kJ/m^2; interfaces 150 and 500 J/m^2), turned into critical stretches by
# Eq. 5 (s_c 0.0036 / 0.0130 / 0.0046 at 0.5 mm), and compressive yield stretches for Eq. 6.
# With it a 70 m/s grain leaves a shallow crater and little else (docs/blade-model.md). Include it
# from a scenario (`include: parameters/literature.yaml`); keys the scenario gives win.
materials:
  gelcoat:     {density: 1400 kg/m^3, youngs_modulus: 7 GPa,   poisson_ratio: 0.33, fracture_energy: 150 J/m^2,  compressive_yield_stretch: -0.02}
  csm:         {density: 1100 kg/m^3, youngs_modulus: 3.5 GPa, poisson_ratio: 0.33, fracture_energy: 1000 J/m^2, compressive_yield_stretch: -0.03}
  glass_epoxy: {density: 2540 kg/m^3, youngs_modulus: 26 GPa,  poisson_ratio: 0.25, fracture_energy: 1000 J/m^2, compressive_yield_stretch: -0.015}

interfaces:                     # delamination toughness (materials.md section 3)
  - {between: [gelcoat, csm],     fracture_energy: 150 J/m^2}
  - {between: [csm, glass_epoxy], fracture_energy: 500 J/m^2}

pd: {failure: critical_stretch, compression: plastic, mass: cell}     # Fig. 2: elastic, perfectly plastic bonds (Eq. 6)
