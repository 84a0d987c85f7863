// LAMMPS peri/pmb's failure rule (pd.failure: lammps; reference/lammps/peri_pmb_formulas.md §3).
#include <gtest/gtest.h>

#include <limits>

#include "helpers.hpp"
#include "pdlee/pd/kernels.hpp"

using namespace pdlee;

namespace {

PdBody two_bonded(double alpha) {
  auto yaml = fmt::format(R"(materials:
  glass: {{density: 2200, youngs_modulus: 22 GPa, poisson_ratio: 0.25, micromodulus: 1.6863e22, critical_stretch: 1e-3, alpha: {}}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [1 mm, 1 mm, 2 mm]}}
  spacing: 1 mm
  horizon: 1.5 mm
  material: glass
pd: {{failure: lammps, compression: elastic, partial_volume: linear}}
time: {{end: 1 us}}
)",
                          alpha);
  PdBody b = build_body(test::scenario(yaml));
  EXPECT_EQ(b.n, 2u);
  EXPECT_EQ(b.bonds(), 2u);
  return b;
}

void set_stretch(PdBody& b, double s) {
  b.u[2][1] = s * b.spacing;
  for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
}

}  // namespace

TEST(LammpsRule, NoBondFailsBeforeS0IsSetThenS0FollowsTheMinimumStretch) {
  PdBody b = two_bonded(0.25);
  set_stretch(b, 2e-3);          // twice s00
  bond_forces_lammps(b, false);  // the set-up call: LAMMPS has no bonds yet, s0 stays +inf
  EXPECT_FALSE(b.bond_code[0] & kBondBroken);
  EXPECT_EQ(b.s0[0], std::numeric_limits<double>::infinity());
  set_stretch(b, 2e-3);
  bond_forces_lammps(b, true);  // first step: still +inf at the check; then s0 = s00 - alpha s_min
  EXPECT_FALSE(b.bond_code[0] & kBondBroken);
  EXPECT_NEAR(b.s0[0], 1e-3 - 0.25 * 2e-3, 1e-15);
  EXPECT_NEAR(b.s0[1], 1e-3 - 0.25 * 2e-3, 1e-15);
  set_stretch(b, 2e-3);
  bond_forces_lammps(b, true);  // now s = 2e-3 > 5e-4: breaks, after acting this step
  EXPECT_TRUE(b.bond_code[0] & kBondBroken);
  EXPECT_TRUE(b.bond_code[1] & kBondBroken);
  const double c = 1.6863e22, V2 = 1e-18,
               lambda = (1.5e-3 + 0.5e-3 - 1e-3) / 1e-3;         // LAMMPS's linear factor at r0 = dx
  EXPECT_NEAR(b.f[2][0] / (c * 2e-3 * V2 * lambda), 1.0, 1e-6);  // the force of the breaking bond still acted
  bond_forces_lammps(b, true);
  EXPECT_EQ(b.s0[0], std::numeric_limits<double>::infinity());  // no intact bond left
}

TEST(LammpsRule, CompressionRaisesTheCriticalStretch) {
  PdBody b = two_bonded(0.25);
  set_stretch(b, -4e-3);
  bond_forces_lammps(b, false);
  bond_forces_lammps(b, true);  // s0 = 1e-3 + 0.25 * 4e-3 = 2e-3
  EXPECT_NEAR(b.s0[0], 2e-3, 1e-15);
  set_stretch(b, 1.5e-3);  // above s00, below s0
  bond_forces_lammps(b, true);
  EXPECT_FALSE(b.bond_code[0] & kBondBroken);
  // alpha = 0 gives a constant critical stretch
  PdBody z = two_bonded(0.0);
  set_stretch(z, -4e-3);
  bond_forces_lammps(z, false);
  bond_forces_lammps(z, true);
  set_stretch(z, 1.5e-3);
  bond_forces_lammps(z, true);
  EXPECT_TRUE(z.bond_code[0] & kBondBroken);
}
