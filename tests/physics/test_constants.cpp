// Constants against the independent numbers of reference/physics/validation.md and report.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "helpers.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/pd/kernels.hpp"

using namespace pdlee;

constexpr double kRel = 5e-4;  // the issue's tolerance for constants
#define EXPECT_REL(a, b, tol) EXPECT_NEAR((a) / (b), 1.0, tol) << #a " = " << (a) << " vs " << (b)

TEST(Constants, MicromodulusEq3AndBulkForm) {
  const double delta = 1.5e-3;
  EXPECT_REL(micromodulus_paper(7e9, 0.33, delta), 4.964e21, kRel);    // gelcoat, Eq. 3
  EXPECT_REL(micromodulus_bulk(7e9, 0.33, delta), 7.767e21, kRel);     // gelcoat, 18K form
  EXPECT_REL(micromodulus_paper(3.5e9, 0.33, delta), 2.482e21, kRel);  // CSM
  EXPECT_REL(micromodulus_bulk(3.5e9, 0.33, delta), 3.884e21, kRel);
  // nu = 1/4: both forms agree exactly (glass/epoxy)
  EXPECT_REL(micromodulus_paper(26e9, 0.25, delta), 1.962e22, kRel);
  EXPECT_NEAR(micromodulus_paper(26e9, 0.25, delta) / micromodulus_bulk(26e9, 0.25, delta), 1.0, 1e-12);
  // LAMMPS example: K = 14.9 GPa, delta = 1.5 mm -> c = 18K/(pi delta^4) = 1.6863e22
  const double K = 14.9e9, nu = 0.25, E = 3 * K * (1 - 2 * nu);
  EXPECT_REL(micromodulus_bulk(E, nu, delta), 1.6863e22, kRel);
}

TEST(Constants, CriticalStretchEq5) {
  const double delta = 1.5e-3;
  const double c_gel = micromodulus_paper(7e9, 0.33, delta);
  EXPECT_REL(critical_stretch_from_energy(150, c_gel, delta), 3.56e-3, kRel);  // the issue's check, to 5e-4
  EXPECT_REL(critical_stretch_from_energy(300, c_gel, delta), 5.03e-3, 2e-3);
  EXPECT_REL(critical_stretch_from_energy(600, c_gel, delta), 7.12e-3, 2e-3);
  const double c_ge = micromodulus_paper(26e9, 0.25, delta);
  EXPECT_REL(critical_stretch_from_energy(1000, c_ge, delta), 4.62e-3, 2e-3);
  EXPECT_REL(critical_stretch_from_energy(5000, c_ge, delta), 1.03e-2, 5e-3);
  // LAMMPS example: s00 = 5e-4 <-> G_c = 10.06 J/m^2
  EXPECT_REL(fracture_energy_from_stretch(5e-4, 1.6863e22, delta), 10.06, kRel);
  // the inverse is exact
  EXPECT_NEAR(fracture_energy_from_stretch(critical_stretch_from_energy(150, c_gel, delta), c_gel, delta), 150.0, 1e-9);
}

TEST(Constants, InterfaceSeriesMicromodulusAndStretch) {
  // peridynamics.md section 5: harmonic c_eff = 3.31e21 (gelcoat/CSM), 4.41e21 (CSM/GFRP);
  // CSM/GFRP G_int = 500 J/m^2 -> s_c = 6.90e-3.
  auto sc = test::scenario(test::box_yaml(8, 8, 8, 0.5e-3, "gelcoat", "", "", "1.5 mm"));
  PdBody b;
  b.horizon = 1.5e-3;
  b.spacing = 0.5e-3;
  b.stencil = make_stencil(b.spacing, b.horizon, PartialVolume::None);
  b.sums = lattice_sums(b.stencil, b.spacing, b.horizon);
  build_pair_table(sc, b);
  const int g = sc.material_index("gelcoat"), c = sc.material_index("csm"), e = sc.material_index("glass_epoxy");
  EXPECT_REL(b.params(g, c).c, 3.31e21, 2e-3);
  EXPECT_REL(b.params(c, e).c, 4.406e21, kRel);
  EXPECT_REL(b.params(c, e).critical_stretch, 6.90e-3, 2e-3);
  // gelcoat/CSM: 200 J/m^2 -> 5.0e-3 (quoted to 2 digits), scaled to the 150 J/m^2 used here
  EXPECT_REL(b.params(g, c).critical_stretch, 5.0e-3 * std::sqrt(150.0 / 200.0), 1e-2);
  EXPECT_EQ(b.params(g, c).c, b.params(c, g).c);
}

TEST(Constants, DerivedPairsOnlyOfMaterialsTheParticlesUse) {
  // A grain-only material (sand) keeps its pair-table row, but is reported neither as a material
  // nor in an interface: only pairs of materials some PD particle has are listed.
  const auto sc =
      test::scenario(test::grain_on_wall_yaml("position: [0, 0, 5 mm], velocity: [0, 0, -1]", "", "end: 1 us"));
  PdBody b = build_body(sc);
  const int sand = sc.material_index("sand");
  ASSERT_EQ(b.nmat, 2);
  EXPECT_EQ(b.pair.size(), 4u);
  EXPECT_GT(b.params(sand, sand).c, 0);  // the kernels' table is whole
  ASSERT_EQ(b.derived.size(), 1u);
  EXPECT_EQ(b.derived[0].name, "gelcoat");
}

TEST(Constants, SphereVolumeMassReproducesTable3) {
  // Table 3: PD particle masses 9.163e-8 / 7.199e-8 / 1.662e-7 kg for d = 0.5 mm.
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [2 mm, 2 mm, 6 mm]}}
  spacing: 0.5 mm
  layers: [{{material: gelcoat, thickness: 2 mm}}, {{material: csm, thickness: 2 mm}}, {{material: glass_epoxy, thickness: 2 mm}}]
pd: {{mass: sphere}}
time: {{end: 1 us}}
)",
                          test::kLaminateMaterials);
  PdBody b = build_body(test::scenario(yaml));
  const double expect[3] = {9.163e-8, 7.199e-8, 1.662e-7};
  int seen[3] = {0, 0, 0};
  for (size_t i = 0; i < b.n; ++i) {
    const int l = b.layer[i];
    EXPECT_REL(b.mass[i], expect[l], kRel);
    ++seen[l];
  }
  EXPECT_GT(seen[0], 0);
  EXPECT_GT(seen[1], 0);
  EXPECT_GT(seen[2], 0);
}

TEST(Constants, StableStepSillingAskari) {
  // validation.md section F: gelcoat 1.99e-7, CSM 2.50e-7, glass/epoxy 1.35e-7 s (paper c, dx 0.5 mm, delta 3 dx).
  for (auto [mat, expect] : {std::pair{"gelcoat", 1.99e-7}, {"csm", 2.50e-7}, {"glass_epoxy", 1.35e-7}}) {
    PdBody b = build_body(test::scenario(test::box_yaml(10, 10, 10, 0.5e-3, mat)));
    EXPECT_REL(stable_time_step(b), expect, 5e-3);  // quoted to 3 digits
  }
}

TEST(Constants, StableStepFollowsTheSurfaceCorrectedBondStiffness) {
  // Silling & Askari's dt_c = min_i sqrt(2 m_i / K_i), K_i = sum_j c V_i V_j nu_ij / |xi_ij| with each
  // bond's factor nu_ij (here the energy surface correction's, which differ from bond to bond). K_i is
  // measured independently as the trace of particle i's own stiffness block, -d f_i / d u_i (central
  // differences of the bond force under displacements of 1e-7 dx, 1e-6), particles more than a horizon
  // apart displaced together. The stiffest particle's bonds are stiffer than the repulsion springs
  // 6 k_c (which bound the step of particles with few bonds), so they set the step.
  const std::string yaml = test::box_yaml(8, 8, 8, 1e-3, "gelcoat", "", "pd: {surface_correction: energy}");
  PdBody b = build_body(test::scenario(yaml));
  ASSERT_TRUE(b.per_bond_scale);
  const double h = 1e-7 * b.spacing;
  std::vector<double> trace(b.n, 0.0);
  auto cell = [&](size_t i, int d) { return std::lround((b.X[d][i] - b.origin[d]) / b.spacing); };
  for (int group = 0; group < 64; ++group) {  // lattice cells equal modulo 4 (> delta / dx) along each axis
    std::vector<size_t> moved;
    for (size_t i = 0; i < b.n; ++i)
      if (cell(i, 0) % 4 == group % 4 && cell(i, 1) % 4 == group / 4 % 4 && cell(i, 2) % 4 == group / 16)
        moved.push_back(i);
    for (int d = 0; d < 3; ++d) {
      std::vector<double> f[2];
      for (int side = 0; side < 2; ++side) {
        for (size_t i : moved) b.u[d][i] = side ? -h : h;
        for (auto& c : b.f) std::fill(c.begin(), c.end(), 0.0);
        bond_forces(b, Compression::Elastic);
        for (size_t i : moved) f[side].push_back(b.f[d][i]);
      }
      for (size_t k = 0; k < moved.size(); ++k) trace[moved[k]] += -(f[0][k] - f[1][k]) / (2 * h);
      for (size_t i : moved) b.u[d][i] = 0;
    }
  }
  double dt = 1e300, kmax = 0;
  for (size_t i = 0; i < b.n; ++i) {
    dt = std::min(dt, std::sqrt(2 * b.mass[i] / trace[i]));
    kmax = std::max(kmax, trace[i]);
  }
  const double c = micromodulus_paper(7e9, 0.33, 3.0001e-3), kc = 15 * c / 3.0001e-3 * b.volume[0] * b.volume[0];
  EXPECT_GT(kmax, 6 * kc) << "the bonds set the step";
  EXPECT_NEAR(stable_time_step(b) / dt, 1.0, 1e-6);
}

TEST(Constants, LatticeSumsMatchReference) {
  // validation.md section D: sc lattice, delta = 3.0001 dx: isotropic 1.1207 / 0.9001, uniaxial 1.0563 / 0.8648.
  const double dx = 1.0, delta = 3.0001;
  auto none = lattice_sums(make_stencil(dx, delta, PartialVolume::None), dx, delta);
  auto lin = lattice_sums(make_stencil(dx, delta, PartialVolume::Linear), dx, delta);
  EXPECT_EQ(make_stencil(dx, delta, PartialVolume::None).size(), 122u);
  EXPECT_NEAR(none.isotropic_ratio, 1.1207, 1e-3 * 1.1207);
  EXPECT_NEAR(none.uniaxial_ratio, 1.0563, 1e-3 * 1.0563);
  EXPECT_NEAR(lin.isotropic_ratio, 0.9001, 1e-3 * 0.9001);
  EXPECT_NEAR(lin.uniaxial_ratio, 0.8648, 1e-3 * 0.8648);
}
