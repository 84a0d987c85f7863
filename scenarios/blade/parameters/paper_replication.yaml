# The paper-replication parameter set for the blade laminate. The paper gives no fracture data
# for the blade; its text points to LAMMPS-style bonds with a small stretch constant ("the
# critical stretch s_0"; section 3.2 sets "s_0" directly; Table 3's masses are rho pi/6 dx^3, a
# LAMMPS sphere atom's). One critical stretch for every layer and interface, 5e-4 (the value of
# LAMMPS's peri examples), reproduces what section 5.1 describes of Figs. 8-14: through-thickness
# damage, delamination at both interfaces, damage in the inner layers, mass removed. The value is
# fixed by the sensitivity study of docs/blade-model.md (s_c = 2.5e-4 ... 1e-3, LAMMPS's failure
# rule, particle mass, compression law); it is a choice, not a measured property: at 0.5 mm it
# means fracture energies of 3.4 / 1.7 / 13.4 J/m^2, far below the literature's.
materials:
  gelcoat:     {density: 1400 kg/m^3, youngs_modulus: 7 GPa,   poisson_ratio: 0.33, critical_stretch: 5e-4, compressive_yield_stretch: -0.02}
  csm:         {density: 1100 kg/m^3, youngs_modulus: 3.5 GPa, poisson_ratio: 0.33, critical_stretch: 5e-4, compressive_yield_stretch: -0.03}
  glass_epoxy: {density: 2540 kg/m^3, youngs_modulus: 26 GPa,  poisson_ratio: 0.25, critical_stretch: 5e-4, compressive_yield_stretch: -0.015}

interfaces:
  - {between: [gelcoat, csm],     critical_stretch: 5e-4}
  - {between: [csm, glass_epoxy], critical_stretch: 5e-4}

pd: {failure: critical_stretch, compression: plastic, mass: sphere}   # Fig. 2: elastic, perfectly plastic bonds (Eq. 6)
