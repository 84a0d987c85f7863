// The run's mass loss (analysis/metrics.cpp) against numbers derived by hand.
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

TEST(Metrics, MassLossCountsTheParticlesAboveTheThresholdWithTheirMass) {
  // Section 5's mass loss: the mass of the particles whose damage exceeds the threshold. A chain of
  // three gelcoat particles along z (1 mm, horizon 1.5 mm: two bonds) whose top particle is pulled
  // away at 20 m/s until its bond breaks: damage 1 at the top, exactly 1/2 in the middle (one of two
  // equal bonds), 0 at the bottom. With the threshold 1/2 only the top particle counts, with its
  // sphere mass rho pi/6 dx^3 (pd.mass: sphere, Table 3); with 0.4 the middle one joins it.
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [1 mm, 1 mm, 3 mm]}}
  spacing: 1 mm
  horizon: 1.5 mm
  material: gelcoat
  boundary: [{{type: velocity, velocity: [0, 0, 20 m/s], region: {{type: box, min: [-1, -1, 2 mm], max: [1, 1, 1]}}}}]
pd: {{mass: sphere}}
time: {{end: 2 us}}
)",
                          test::kLaminateMaterials);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  ASSERT_EQ(sim.body().n, 3u);
  ASSERT_EQ(sim.body().bonds(), 4u);
  while (sim.system().time < sc.time.end) sim.step();
  Fields f;
  compute_fields(sim, f);
  const BodyGroups groups = body_groups(sim.body());
  const Sample half = take_sample(sim, 0.5, f, groups);
  ASSERT_EQ(f.damage.size(), 3u);
  EXPECT_EQ(f.damage[0], 0.0);
  EXPECT_EQ(f.damage[1], 0.5);
  EXPECT_EQ(f.damage[2], 1.0);
  const double m = 1400 * std::numbers::pi / 6 * 1e-9;
  EXPECT_EQ(half.damaged_particles, 2u);
  EXPECT_EQ(half.removed_particles, 1u) << "damage equal to the threshold does not count";
  EXPECT_NEAR(half.mass_removed / m, 1.0, 1e-12);
  const Sample lower = take_sample(sim, 0.4, f, groups);
  EXPECT_EQ(lower.removed_particles, 2u);
  EXPECT_NEAR(lower.mass_removed / (2 * m), 1.0, 1e-12);
}
