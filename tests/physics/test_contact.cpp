// Short-range repulsion between PD particles (pd/contact.cpp): a linear spring k (d - r) below the
// contact distance d, k = factor * c V_i V_j / delta, for any pair, bonded or not.
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

namespace {

// Two particles 6 spacings apart (beyond the horizon: no bond), moving towards each other at v.
Scenario two_particles(double v) {
  return test::scenario(fmt::format(R"({0}
target:
  shape: {{type: box, min: [0, 0, 0], max: [7 mm, 1 mm, 1 mm]}}
  spacing: 1 mm
  material: glass_epoxy
  remove: [{{type: box, min: [1 mm, -1 mm, -1 mm], max: [6 mm, 2 mm, 2 mm]}}]
  initial_velocity:
    - {{region: {{type: box, min: [-1 mm, -1 mm, -1 mm], max: [1 mm, 2 mm, 2 mm]}}, velocity: [{1}, 0, 0]}}
    - {{region: {{type: box, min: [6 mm, -1 mm, -1 mm], max: [8 mm, 2 mm, 2 mm]}}, velocity: [-{1}, 0, 0]}}
pd: {{contact_distance: 0.9, contact_stiffness: 15}}
time: {{end: 1 ms}}
)", test::kLaminateMaterials, v));
}

}  // namespace

TEST(Contact, UnbondedParticlesCollideAsALinearSpring) {
  const double v = 20.0;
  Scenario sc = two_particles(v);
  Simulation sim(sc);
  PdBody& b = sim.body();
  ASSERT_EQ(b.n, 2u);
  ASSERT_EQ(b.bonds(), 0u);
  const double d = 0.9 * b.spacing;
  const double k = 15.0 * b.params(b.material[0], b.material[1]).c * b.volume[0] * b.volume[1] / b.horizon;
  const double mu = 0.5 * b.mass[0];
  // Linear spring: max overlap v_rel sqrt(mu / k); contact lasts pi sqrt(mu / k).
  const double omega = std::sqrt(k / mu), overlap = 2 * v / omega, duration = std::numbers::pi / omega;
  sim.set_dt(duration / 400);
  double rmin = 1e9, t_in = -1, t_out = -1;
  const double E0 = sim.energies().total();
  double worst = 0;
  for (int s = 0; s < 200000 && t_out < 0; ++s) {
    sim.step();
    const double r = b.position(1).x - b.position(0).x;
    rmin = std::min(rmin, r);
    if (r < d && t_in < 0) t_in = sim.system().time;
    if (t_in > 0 && r > d) t_out = sim.system().time;
    worst = std::max(worst, std::abs(sim.energies().total() / E0 - 1));
  }
  ASSERT_GT(t_out, 0);
  EXPECT_NEAR((d - rmin) / overlap, 1.0, 0.01);
  EXPECT_NEAR((t_out - t_in) / duration, 1.0, 0.01);
  EXPECT_NEAR(b.v[0][0] / -v, 1.0, 1e-3);  // elastic rebound
  EXPECT_NEAR(b.v[0][1] / v, 1.0, 1e-3);
  EXPECT_LT(worst, 1e-3);  // kinetic <-> contact energy, booked in Energies::contact
}

TEST(Contact, CrushedBondedMaterialDoesNotPassThroughItself) {
  // Two bonded particles with a compressive plateau (Eq. 6): beyond s_yc the bond force is capped,
  // so only the repulsion stops them. They must stay apart and come back.
  const double v = 400.0;
  auto yaml = fmt::format(R"({0}
target:
  shape: {{type: box, min: [0, 0, 0], max: [2 mm, 1 mm, 1 mm]}}
  spacing: 1 mm
  horizon: 1.5 mm
  material: gelcoat
  initial_velocity:
    - {{region: {{type: box, min: [-1 mm, -1 mm, -1 mm], max: [1 mm, 2 mm, 2 mm]}}, velocity: [{1}, 0, 0]}}
    - {{region: {{type: box, min: [1 mm, -1 mm, -1 mm], max: [3 mm, 2 mm, 2 mm]}}, velocity: [-{1}, 0, 0]}}
pd: {{compression: capped}}
time: {{end: 1 ms}}
)", test::kLaminateMaterials, v);
  Scenario sc = test::scenario(yaml);
  PdBody body = build_body(sc);
  for (auto& p : body.pair) p.yield_stretch = -0.02;  // every pair: the body is one material
  Simulation sim(sc, std::move(body));
  PdBody& b = sim.body();
  ASSERT_EQ(b.bonds(), 2u);
  sim.set_dt(sim.time_step().dt / 20);
  double rmin = 1e9;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    rmin = std::min(rmin, b.position(1).x - b.position(0).x);
  }
  // With the cap alone (force c s_yc V V) the particles would cross; the repulsion holds them.
  const double cap_work = b.params(b.material[0], b.material[1]).c * 0.02 * b.volume[0] * b.volume[1] * b.spacing;  // cap force x one spacing
  ASSERT_GT(0.5 * b.mass[0] * v * v * 2, cap_work);
  EXPECT_GT(rmin, 0.3 * b.spacing);
  EXPECT_LT(rmin, 0.9 * b.spacing);     // the repulsion did act
  EXPECT_GT(b.v[0][1] - b.v[0][0], 0);  // separating again
}

TEST(Contact, TheStableStepAccountsForTheRepulsion) {
  // Without bonds only the repulsion limits the step (stability: a pair spring resolved by about
  // 5 steps at safety 0.8); the particles must not tunnel through each other and must come back.
  const double v = 20.0;
  Scenario sc = two_particles(v);
  Simulation sim(sc);
  PdBody& b = sim.body();
  const double k = 15.0 * b.params(b.material[0], b.material[1]).c * b.volume[0] * b.volume[1] / b.horizon;
  EXPECT_NEAR(sim.time_step().stable / std::sqrt(2 * b.mass[0] / (6 * k)), 1.0, 1e-12);
  double rmin = 1e9;
  while (sim.system().time < 300e-6) {  // the gap closes after about 130 us
    sim.step();
    rmin = std::min(rmin, b.position(1).x - b.position(0).x);
  }
  EXPECT_GT(rmin, 0.5 * b.spacing);
  // bounced back; a 5-step contact is resolved to first order only (issue 4 adds contact-time limits)
  EXPECT_NEAR(b.v[0][0] / -v, 1.0, 0.1);
}
