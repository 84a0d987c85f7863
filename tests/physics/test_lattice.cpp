// The discrete sc lattice against its closed-form energy density (validation.md section D),
// bond breaking, damage and the plane fracture energy.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "helpers.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/pd/kernels.hpp"

using namespace pdlee;

namespace {

const double kDelta = 3.0001e-3;  // horizon of the 1 mm lattices below

// A fully periodic block; homogeneous strain is imposed on the periodic cell itself by mapping
// every reference bond vector xi -> (I + eps) xi while keeping |xi| as the reference length, so
// that wrapped bonds see the same strain as the others.
PdBody strained_block(const std::string& top, Vec3 strain) {
  auto sc = test::scenario(test::box_yaml(8, 8, 8, 1e-3, "glass_epoxy", "  periodic: [x, y, z]", top));
  PdBody b = build_body(sc);
  for (auto& e : b.stencil)
    for (int d = 0; d < 3; ++d) e.xi[d] *= 1.0 + strain[d];
  return b;
}

double energy_ratio(const std::string& top, bool isotropic) {
  const double eps = 1e-4;
  const double c = micromodulus_paper(26e9, 0.25, kDelta);  // nominal c, before any calibration
  PdBody b = strained_block(top, isotropic ? Vec3{eps, eps, eps} : Vec3{0, 0, eps});
  const double W = bond_energy(b, Compression::Elastic) / (double(b.n) * b.volume[0]);
  const double d4 = std::pow(kDelta, 4), pi = std::numbers::pi;
  // Continuum PMB: isotropic 9K eps^2/2 with K = pi c delta^4/18; uniaxial strain (lambda + 2 mu) eps^2/2
  // = 0.6 E_PD eps^2 with E_PD = pi c delta^4/12.
  const double W0 = isotropic ? 4.5 * (pi * c * d4 / 18.0) * eps * eps : 0.6 * (pi * c * d4 / 12.0) * eps * eps;
  return W / W0;
}

}  // namespace

TEST(Lattice, PeriodicBlockEnergyDensityMatchesClosedForm) {
  // validation.md section D, delta = 3.0001 dx: 1.1207 isotropic / 1.0563 uniaxial without partial
  // volumes, 0.9001 / 0.8648 with LAMMPS's linear factor; +-0.1%.
  EXPECT_NEAR(energy_ratio("", true), 1.1207, 1.1207e-3);
  EXPECT_NEAR(energy_ratio("", false), 1.0563, 1.0563e-3);
  EXPECT_NEAR(energy_ratio("pd: {partial_volume: linear}", true), 0.9001, 0.9001e-3);
  EXPECT_NEAR(energy_ratio("pd: {partial_volume: linear}", false), 0.8648, 0.8648e-3);
}

TEST(Lattice, CalibrationGivesTheInputYoungsModulusForAnyPoissonRatio) {
  // gelcoat, nu = 0.33: bond-based PD has nu = 1/4, so the calibration matches E (not the shear
  // modulus of Eq. 3). Measured: uniaxial-strain energy = 0.6 E eps^2 with E = 7 GPa.
  const double eps = 1e-4;
  auto sc =
      test::scenario(test::box_yaml(8, 8, 8, 1e-3, "gelcoat", "  periodic: [x, y, z]", "pd: {calibration: lattice}"));
  PdBody b = build_body(sc);
  for (auto& e : b.stencil) e.xi[2] *= 1.0 + eps;
  const double W = bond_energy(b, Compression::Elastic) / (double(b.n) * b.volume[0]);
  EXPECT_NEAR(W / (0.6 * 7e9 * eps * eps), 1.0, 1e-3);
  EXPECT_NEAR(b.derived[0].effective_youngs_modulus / 7e9, 1.0, 1e-9);  // what summary.json reports
}

TEST(Lattice, CalibrationMakesUniaxialStiffnessExact) {
  EXPECT_NEAR(energy_ratio("pd: {calibration: lattice}", false), 1.000, 1e-3);
  EXPECT_NEAR(energy_ratio("pd: {calibration: lattice, partial_volume: linear}", false), 1.000, 1e-3);
  // the sc lattice is not isotropic: calibrated in uniaxial strain, isotropic reads 1.1207/1.0563 = 1.061
  EXPECT_NEAR(energy_ratio("pd: {calibration: lattice}", true), 1.1207 / 1.0563, 1.5e-3);
}

TEST(Lattice, HomogeneousStrainGivesNoNetForceAndTheLatticeStress) {
  const double eps = 3e-4;
  PdBody b = strained_block("", {0, 0, eps});
  bond_forces(b, Compression::Elastic);
  // scale: the force of one axial nearest-neighbour bond at this strain
  const double f1 = b.pair[b.material[0] * b.nmat + b.material[0]].c * eps * b.volume[0] * b.volume[0];
  double worst = 0;
  for (size_t i = 0; i < b.n; ++i)
    worst = std::max({worst, std::abs(b.f[0][i]), std::abs(b.f[1][i]), std::abs(b.f[2][i])});
  EXPECT_LT(worst, 1e-9 * f1);
  // Virial stress of every particle: sigma_zz = dW/deps = 1.0563 x (lambda + 2 mu) eps with
  // lambda + 2 mu = 1.2 E_PD; sigma_xx / sigma_zz = sum n_x^2 n_z^2 / sum n_z^4 over the stencil
  // (1/3 in the continuum, nu = 1/4).
  std::vector<double> phi, s6, vm;
  observe_bonds(b, Compression::Elastic, phi, s6, vm);
  const double c = micromodulus_paper(26e9, 0.25, kDelta);
  const double szz = 1.0563 * 1.2 * pmb_youngs_modulus(c, kDelta) * eps;
  double a = 0, z = 0;
  for (const auto& e : b.stencil) {
    const double nx = e.n[0] / std::sqrt(double(e.n[0] * e.n[0] + e.n[1] * e.n[1] + e.n[2] * e.n[2]));
    const double nz = e.n[2] / std::sqrt(double(e.n[0] * e.n[0] + e.n[1] * e.n[1] + e.n[2] * e.n[2]));
    a += nx * nx * nz * nz * e.r0;
    z += nz * nz * nz * nz * e.r0;
  }
  for (size_t i = 0; i < b.n; i += 37) {
    EXPECT_NEAR(s6[2 * b.n + i] / szz, 1.0, 1e-3);  // (component c of particle i at c n + i)
    EXPECT_NEAR(s6[0 * b.n + i] / s6[2 * b.n + i], a / z, 1e-3);
    EXPECT_NEAR(s6[3 * b.n + i], 0.0, 1e-9 * szz);  // no shear
    EXPECT_EQ(phi[i], 0.0);
  }
}

namespace {

// Two particles, one bond along z, between two materials (1 cell each) or of one material, on a
// lattice of spacing dx (horizon 1.5 dx); materials: the materials block.
PdBody pair_body(const std::string& lower, const std::string& upper, const std::string& top = "",
                 const std::string& materials = test::kLaminateMaterials, double dx = 1e-3) {
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [{}, {}, {}]}}
  spacing: {}
  horizon: {}
  layers: [{{material: {}, thickness: {}}}, {{material: {}, thickness: {}}}]
{}
time: {{end: 1 us}}
)",
                          materials, dx, dx, 2 * dx, dx, 1.5 * dx, upper, dx, lower, dx, top);
  PdBody b = build_body(test::scenario(yaml));
  EXPECT_EQ(b.n, 2u);
  EXPECT_EQ(b.bonds(), 2u);
  return b;
}

bool stretch_and_check(PdBody& b, double s) {
  // particle 0 is at the bottom (z = 0.5 mm); move particle 1 so that the bond has stretch s
  b.u[2][0] = 0;
  b.u[2][1] = s * b.spacing;
  for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
  bond_forces(b, Compression::Capped);
  return !(b.bond_code[0] & kBondBroken);
}

}  // namespace

TEST(Bonds, BreakAboveCriticalStretchAndNeverHeal) {
  PdBody b = pair_body("gelcoat", "gelcoat");
  // Eq. 5 with Eq. 3's c, written out (gelcoat, G_c = 150 J/m^2, delta = 1.5 mm)
  const double pi = std::numbers::pi, delta = 1.5e-3;
  const double c = 15 * 7e9 / (pi * std::pow(delta, 4) * (1 + 0.33));
  const double sc = std::sqrt(10 * 150 / (pi * c * std::pow(delta, 5)));
  EXPECT_NEAR(b.params(b.material[0], b.material[1]).critical_stretch / sc, 1.0, 1e-12);
  EXPECT_TRUE(stretch_and_check(b, sc * (1 - 1e-9)));
  EXPECT_GT(std::abs(b.f[2][0]), 0.0);
  EXPECT_FALSE(stretch_and_check(b, sc * (1 + 1e-9)));
  EXPECT_TRUE(b.bond_code[1] & kBondBroken);  // the other copy breaks in the same call
  EXPECT_EQ(b.f[2][0], 0.0);                  // a broken bond carries no force
  EXPECT_FALSE(stretch_and_check(b, 0.0));    // back to rest: still broken
  EXPECT_FALSE(stretch_and_check(b, -0.01));
}

TEST(Bonds, InterfaceBondsBreakAtTheInterfaceStretch) {
  // CSM/glass-epoxy interface, G_int = 500 J/m^2, series micromodulus -> s_c from Eq. 5 with c_eff
  PdBody b = pair_body("csm", "glass_epoxy");
  ASSERT_NE(b.material[0], b.material[1]);
  const auto& p = b.params(b.material[0], b.material[1]);
  const double c1 = micromodulus_paper(3.5e9, 0.33, 1.5e-3), c2 = micromodulus_paper(26e9, 0.25, 1.5e-3);
  const double ceff = 2 * c1 * c2 / (c1 + c2);
  EXPECT_NEAR(p.c / ceff, 1.0, 1e-12);
  const double sint = critical_stretch_from_energy(500, ceff, 1.5e-3);
  EXPECT_NEAR(p.critical_stretch / sint, 1.0, 1e-12);
  // the interface value lies between the two materials' own values here, so this is not either side's
  EXPECT_TRUE(stretch_and_check(b, sint * (1 - 1e-9)));
  EXPECT_FALSE(stretch_and_check(b, sint * (1 + 1e-9)));
  // the 'weaker' strength rule takes the smaller of the two materials' critical stretches
  PdBody w = pair_body("csm", "glass_epoxy", "pd: {interface_strength: weaker}");
  EXPECT_NEAR(w.params(w.material[0], w.material[1]).critical_stretch, critical_stretch_from_energy(1000, c2, 1.5e-3),
              1e-15);
}

TEST(Bonds, CompressionBelowYieldCarriesExactlyTheCap) {
  // Eq. 6: below s_yc the bond force is c * s_yc (times V_i V_j)
  auto top = "pd: {compression: capped}";
  PdBody b = pair_body("gelcoat", "gelcoat", top);
  auto& p = b.pair[b.material[0] * b.nmat + b.material[0]];
  p.yield_stretch = -0.02;
  const double cap = p.c * p.yield_stretch * b.volume[0] * b.volume[1];
  for (double s : {-0.03, -0.05, -0.2}) {
    stretch_and_check(b, s);
    EXPECT_DOUBLE_EQ(b.f[2][0], cap);  // particle 0 is pushed down (away from 1) by |c s_yc V V|
    EXPECT_DOUBLE_EQ(b.f[2][1], -cap);
  }
  stretch_and_check(b, -0.01);  // above the yield stretch: elastic
  EXPECT_NEAR(b.f[2][1], -p.c * -0.01 * b.volume[0] * b.volume[1], 1e-9 * std::abs(cap));
}

TEST(Bonds, ABondExactlyAtTheCriticalStretchStillActs) {
  // mu = 1 until s has once exceeded s_c (docs/model.md): at s = s_c exactly the bond holds and acts.
  // dx = 2^-10 m and s_c = 2^-9 make the stretch exact: |xi + eta| = dx (1 + 2^-9) and its square are
  // representable, so s = s_c to the bit in the row kernel (whose length is a rounded square root).
  const double dx = std::ldexp(1.0, -10), sc = std::ldexp(1.0, -9);
  PdBody b = pair_body("gelcoat", "gelcoat", "", test::kLaminateMaterials, dx);
  auto& p = b.pair[b.material[0] * b.nmat + b.material[0]];
  p.critical_stretch = sc;
  const double VV = b.volume[0] * b.volume[1];
  for (const double s : {sc, sc + std::ldexp(1.0, -40)}) {
    b.u[2][1] = s * dx;
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
    const uint64_t broken = bond_forces_directed(b, Compression::Capped);
    if (s == sc) {
      EXPECT_EQ(broken, 0u);
      EXPECT_FALSE(b.bond_code[0] & kBondBroken);
      EXPECT_NEAR(b.f[2][0] / (p.c * sc * VV), 1.0, 1e-12);  // Eq. 2: c s_c V V, pulling 0 up
      EXPECT_NEAR(b.f[2][1] / (-p.c * sc * VV), 1.0, 1e-12);
    } else {
      EXPECT_EQ(broken, 2u) << "just above s_c both copies break";
      EXPECT_EQ(b.f[2][0], 0.0);
    }
  }
}

TEST(Bonds, InterfaceBondsYieldAtTheWeakerSidesStretch) {
  // Eq. 6 across an interface (docs/model.md): gelcoat s_yc = -0.01, CSM -0.02; the bond between them
  // carries c_int max(s, -0.01) V V, the weaker side's plateau, with the series c_int = 2 c1 c2 / (c1 + c2).
  PdBody b = pair_body("csm", "gelcoat", "pd: {compression: capped}", test::with_yield_stretches(-0.01, -0.02, -0.03));
  ASSERT_NE(b.material[0], b.material[1]);
  const double c1 = micromodulus_paper(7e9, 0.33, 1.5e-3), c2 = micromodulus_paper(3.5e9, 0.33, 1.5e-3);
  const double cint = 2 * c1 * c2 / (c1 + c2), VV = b.volume[0] * b.volume[1];
  for (const double s : {-0.005, -0.015, -0.05}) {
    stretch_and_check(b, s);
    const double expect = -cint * std::max(s, -0.01) * VV;  // on the upper particle, pushed up
    EXPECT_NEAR(b.f[2][1] / expect, 1.0, 1e-9) << "s = " << s;
    EXPECT_EQ(b.f[2][0], -b.f[2][1]);
  }
}

TEST(Bonds, PlateauEnergyIsTheWorkDoneThroughThePlateau) {
  // Eq. 6 as printed is path-independent: a bond crushed below s_yc holds the work done on it, the
  // integral of its force over the displacement. One bond of one material (s_yc = -0.01) and one across
  // the gelcoat/CSM interface (the weaker side's -0.01) are crushed quasi-statically to s = -0.04 in
  // 4000 steps; the work is the trapezoid sum of the kernel's force (the force is linear in the
  // displacement on either side of the kink: error ~ step^2, 1e-8 here). The bond energy booked by
  // the rows (bond_energy) and by the tiled observers must equal it (1e-6), and the observers'
  // virial stress carries the plateau force (sigma_zz = f dz / (2 V) at each end).
  for (const auto& [lower, upper] : {std::pair{"gelcoat", "gelcoat"}, std::pair{"csm", "gelcoat"}}) {
    PdBody b = pair_body(lower, upper, "pd: {compression: capped}", test::with_yield_stretches(-0.01, -0.02, -0.03));
    const double ds = -0.04 / 4000, du = ds * b.spacing;
    double work = 0, f_before = 0;
    for (int k = 1; k <= 4000; ++k) {
      stretch_and_check(b, k * ds);
      work += -0.5 * (f_before + b.f[2][1]) * du;  // done on the moving upper particle against the bond
      f_before = b.f[2][1];
    }
    const std::string what = std::string(lower) + "/" + upper;
    ASSERT_GT(work, 0.0) << what;
    EXPECT_NEAR(bond_energy(b, Compression::Capped) / work, 1.0, 1e-6) << what << ": rows";
    std::vector<double> damage, s6, vm;
    ASSERT_TRUE(b.tiles.built);
    EXPECT_NEAR(observe_bonds(b, Compression::Capped, damage, s6, vm) / work, 1.0, 1e-6) << what << ": tiles";
    const double dz = b.spacing * (1 - 0.04);
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_NEAR(s6[2 * b.n + i] / (-b.f[2][1] * dz / (2 * b.volume[i])), 1.0, 1e-9) << what << ": stress of " << i;
      EXPECT_EQ(damage[i], 0.0) << what;
    }
  }
}

TEST(Bonds, PlasticCompressionKeepsAPermanentSet) {
  PdBody b = pair_body("gelcoat", "gelcoat", "pd: {compression: plastic}");
  auto& p = b.pair[b.material[0] * b.nmat + b.material[0]];
  p.yield_stretch = -0.02;
  const double VV = b.volume[0] * b.volume[1];
  b.u[2][1] = -0.05 * b.spacing;
  bond_forces(b, Compression::Plastic);  // yields: plastic stretch -0.03
  ASSERT_TRUE(b.tiles.holds_plastic());
  for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
  b.u[2][1] = -0.03 * b.spacing;  // unload to the permanent set: no force
  bond_forces(b, Compression::Plastic);
  EXPECT_NEAR(b.f[2][1], 0.0, 1e-6 * p.c * 0.02 * VV);
  const std::vector<float> set = plastic_set(b);
  ASSERT_EQ(set.size(), 2u);
  EXPECT_NEAR(set[0], -0.03, 1e-6);
  EXPECT_EQ(set[1], set[0]) << "both copies";
  // the work of the plateau over the set, c |s_yc| |s_p| |xi| V V w, half at each end
  const double want = p.c * 0.02 * 0.03 * b.spacing * VV * b.bond_factor(0);
  EXPECT_NEAR(b.plastic_work[0] + b.plastic_work[1], want, 1e-6 * want);
  EXPECT_EQ(b.plastic_work[0], b.plastic_work[1]);
}

TEST(Bonds, PlasticBondBreaksOnItsElasticStretch) {
  PdBody b = pair_body("gelcoat", "gelcoat", "pd: {compression: plastic}");
  auto& p = b.pair[b.material[0] * b.nmat + b.material[0]];
  p.yield_stretch = -0.02;
  const double sc = p.critical_stretch;
  b.u[2][1] = -0.05 * b.spacing;
  bond_forces(b, Compression::Plastic);  // plastic set s_p = -0.03
  const double sp = plastic_set(b)[0];
  b.u[2][1] = (sp + sc * (1 - 1e-6)) * b.spacing;
  bond_forces(b, Compression::Plastic);
  EXPECT_FALSE(b.bond_code[0] & kBondBroken);
  b.u[2][1] = (sp + sc * (1 + 1e-6)) * b.spacing;  // elastic stretch just above s_c, total stretch still < 0
  bond_forces(b, Compression::Plastic);
  EXPECT_TRUE(b.bond_code[0] & kBondBroken);
  EXPECT_EQ(plastic_set(b), std::vector<float>(2, 0.0f)) << "a broken bond keeps no set";
}

TEST(Damage, ZeroIntactOneIsolated) {
  PdBody b = build_body(test::scenario(test::box_yaml(6, 6, 6, 1e-3, "gelcoat")));
  std::vector<double> phi;
  compute_damage(b, phi);
  for (double v : phi) EXPECT_EQ(v, 0.0);
  const size_t i = 3 * 36 + 3 * 6 + 3;
  for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) b.bond_code[k] |= kBondBroken;
  compute_damage(b, phi);
  EXPECT_EQ(phi[i], 1.0);
  // a neighbour lost exactly one bond of its family
  const size_t j = i + 1;
  const double expect = 1.0 / double(b.bond_offset[j + 1] - b.bond_offset[j]);
  EXPECT_NEAR(phi[j], 0.0, 1e-15);  // i's bonds were broken only on i's side so far
  for (uint32_t k = b.bond_offset[j]; k < b.bond_offset[j + 1]; ++k)
    if (b.partner(j, k) == i) b.bond_code[k] |= kBondBroken;
  compute_damage(b, phi);
  EXPECT_NEAR(phi[j], expect, 1e-14);
}

namespace {

// Energy to cut every bond crossing the plane z = L/2 of a block periodic in x and y, per unit
// area, by separating the two halves slowly (steps of s_c dx / 1500), as a ratio to G_c. It is
// measured as the work done on the moving half (sum of -F_z dD with the bond force F_z it feels),
// and checked against the energy the broken bonds booked.
double plane_energy_ratio(const std::string& top) {
  const double dx = 1e-3;
  auto sc = test::scenario(test::box_yaml(7, 7, 8, dx, "gelcoat", "  periodic: [x, y]", top));
  PdBody b = build_body(sc);
  const double s_c = b.pair[b.material[0] * b.nmat + b.material[0]].critical_stretch;
  const double step = s_c * dx / 1500;
  const double zmid = 4 * dx + b.origin.z - 0.5 * dx;
  double work = 0, force_before = 0;
  for (int k = 1; k < 200000; ++k) {
    for (size_t i = 0; i < b.n; ++i)
      if (b.X[2][i] > zmid) b.u[2][i] = k * step;
    // the work of the force held during the increment (midpoint of the force before and after)
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
    bond_forces(b, Compression::Elastic);
    double f = 0;
    for (size_t i = 0; i < b.n; ++i)
      if (b.X[2][i] > zmid) f += b.f[2][i];
    work += -0.5 * (force_before + f) * step;
    force_before = f;
    if (k % 500 == 0) {
      uint64_t crossing_intact = 0;
      for (size_t i = 0; i < b.n; ++i)
        for (uint32_t q = b.bond_offset[i]; q < b.bond_offset[i + 1]; ++q)
          if (!(b.bond_code[q] & kBondBroken) && ((b.X[2][i] > zmid) != (b.X[2][b.partner(i, q)] > zmid)))
            ++crossing_intact;
      if (crossing_intact == 0) break;
    }
  }
  double released = 0;
  for (double e : b.released_energy) released += e;
  const double area = 7 * dx * 7 * dx;
  const double ratio = work / area / 150.0;
  std::printf("plane energy / G_c = %.5f as work, %.5f as booked (%s)\n", ratio, released / area / 150.0, top.c_str());
  EXPECT_NEAR(released / work, 1.0, 2e-3);  // the bookkeeping matches the work
  return ratio;
}

}  // namespace

TEST(Fracture, PlaneEnergyEqualsLatticeValue) {
  // validation: 1.147 G_c at delta = 3 dx without partial volumes, 0.873 G_c with LAMMPS's factor (+-0.5%)
  EXPECT_NEAR(plane_energy_ratio(""), 1.147, 1.147 * 5e-3);
  EXPECT_NEAR(plane_energy_ratio("pd: {partial_volume: linear}"), 0.873, 0.873 * 5e-3);
  // the lattice calibration makes it G_c
  EXPECT_NEAR(plane_energy_ratio("pd: {calibration: lattice}"), 1.0, 5e-3);
}

namespace {

// Whole free block (no periodic faces) under homogeneous uniaxial strain along z: total bond
// energy over the continuum value 0.6 E_PD eps^2 V_total. Points within delta of a face lose bonds.
double free_block_ratio(const std::string& top) {
  const double eps = 1e-4;
  auto sc = test::scenario(test::box_yaml(12, 12, 12, 1e-3, "glass_epoxy", "", top));
  PdBody b = build_body(sc);
  for (size_t i = 0; i < b.n; ++i) b.u[2][i] = eps * b.X[2][i];
  const double c = micromodulus_paper(26e9, 0.25, kDelta);
  const double W0 = 0.6 * pmb_youngs_modulus(c, kDelta) * eps * eps * double(b.n) * b.volume[0];
  return bond_energy(b, Compression::Elastic) / W0;
}

}  // namespace

TEST(Lattice, SurfaceCorrectionIgnoresMaterialInterfaces) {
  // A fully periodic CSM / glass-epoxy stack has no free surface: every bond factor must be the
  // bulk value 1/1.0563, also next to the interface (the interface rule alone sets those bonds).
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [8 mm, 8 mm, 16 mm]}}
  spacing: 1 mm
  layers: [{{material: csm, thickness: 8 mm}}, {{material: glass_epoxy, thickness: 8 mm}}]
  periodic: [x, y, z]
pd: {{surface_correction: energy}}
time: {{end: 1 us}}
)",
                          test::kLaminateMaterials);
  PdBody b = build_body(test::scenario(yaml));
  double lo = 1e9, hi = -1e9;
  for (float g : b.bond_scale) {
    lo = std::min(lo, double(g));
    hi = std::max(hi, double(g));
  }
  EXPECT_NEAR(lo * 1.0563, 1.0, 2e-4);
  EXPECT_NEAR(hi * 1.0563, 1.0, 2e-4);
  // and the reported E is the continuum one
  for (const auto& d : b.derived)
    if (d.a == d.b) {
      EXPECT_NEAR(d.effective_youngs_modulus / pmb_youngs_modulus(d.micromodulus, kDelta), 1.0, 1e-6);
    }
}

TEST(Lattice, SurfaceCorrectionRemovesSkinSoftening) {
  // Without correction the skin is soft (and the bulk 5.6% stiff); the energy correction makes
  // every point's uniaxial energy the continuum value, so the whole block reads 1 within 2%.
  const double raw = free_block_ratio("");
  const double corrected = free_block_ratio("pd: {surface_correction: energy}");
  std::printf("free 12^3 block, uniaxial strain: W/W_continuum = %.4f raw, %.4f corrected\n", raw, corrected);
  EXPECT_LT(raw, 0.9);
  EXPECT_NEAR(corrected, 1.0, 0.02);
}
