// Short-range repulsion between PD particles (pd/contact.cpp): a linear spring k (d - r) below the
// contact distance d, k = factor * c V_i V_j / delta, for any pair, bonded or not.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "helpers.hpp"
#include "pdlee/pd/kernels.hpp"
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
)",
                                    test::kLaminateMaterials, v));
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
)",
                          test::kLaminateMaterials, v);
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
  const double cap_work = b.params(b.material[0], b.material[1]).c * 0.02 * b.volume[0] * b.volume[1] *
                          b.spacing;  // cap force x one spacing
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

namespace {

// Forces of every pair closer than its contact distance, by brute force over all pairs in index
// order (the list's rows are in index order too, so the sums are the same bit for bit).
std::array<std::vector<double>, 3> brute_force_repulsion(const PdBody& b, double d0) {
  std::array<std::vector<double>, 3> f;
  for (auto& c : f) c.assign(b.n, 0.0);
  for (size_t i = 0; i < b.n; ++i) {
    double ax = 0, ay = 0, az = 0;
    for (size_t j = 0; j < b.n; ++j) {
      if (j == i) continue;
      double dx = (b.X[0][j] + b.u[0][j]) - (b.X[0][i] + b.u[0][i]);
      double dy = (b.X[1][j] + b.u[1][j]) - (b.X[1][i] + b.u[1][i]);
      double dz = (b.X[2][j] + b.u[2][j]) - (b.X[2][i] + b.u[2][i]);
      minimum_image(b, dx, dy, dz);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= d0 * d0 || r2 == 0) continue;
      const double r = std::sqrt(r2);
      const double fm = -b.params(b.material[i], b.material[j]).contact_k * b.volume[i] * b.volume[j] * (d0 - r) / r;
      ax += fm * dx;
      ay += fm * dy;
      az += fm * dz;
    }
    f[0][i] = ax;
    f[1][i] = ay;
    f[2][i] = az;
  }
  return f;
}

}  // namespace

// The candidate list is rebuilt only when two particles may have come closer by the skin: through
// 60 steps of random motion (fragments crossing cells, particles piling up), the repulsion equals
// the brute-force sum over all pairs exactly, for the default skin and a smaller one, in an open
// and a small periodic box (two cells per axis: the cell scan must not count a neighbour twice).
TEST(Contact, CandidateListMissesNoPairAndTheSkinChangesNothing) {
  for (const char* extra : {"", "  periodic: [x, y, z]"}) {
    PdBody b = build_body(
        test::scenario(test::box_yaml(4, 4, 4, 1e-3, "gelcoat", extra, "pd: {contact_distance: 0.9}", "1.5001 dx")));
    const double d0 = 0.9 * b.spacing;
    ShortRangeContact wide(d0, ShortRangeContact::lattice_skin(0.9) * b.spacing), narrow(d0, 0.1 * b.spacing);
    std::mt19937 rng(7);
    std::normal_distribution<double> N(0.0, 0.04 * b.spacing);
    size_t touching = 0;
    for (int step = 0; step < 60; ++step) {
      for (int d = 0; d < 3; ++d)
        for (size_t i = 0; i < b.n; ++i)
          b.u[d][i] += N(rng) + (i % 7 == 0 ? 0.03 * b.spacing : 0.0);  // some drift across
      PdBody p = b, q = b;
      for (int d = 0; d < 3; ++d) {
        std::fill(p.f[d].begin(), p.f[d].end(), 0.0);
        std::fill(q.f[d].begin(), q.f[d].end(), 0.0);
      }
      wide.compute(p);
      narrow.compute(q);
      const auto ref = brute_force_repulsion(b, d0);
      for (int d = 0; d < 3; ++d) {
        ASSERT_EQ(p.f[d], ref[d]) << "skin " << ShortRangeContact::lattice_skin(0.9) << ", step " << step
                                  << (extra[0] ? ", periodic" : "");
        ASSERT_EQ(q.f[d], ref[d]) << "skin 0.1, step " << step << (extra[0] ? ", periodic" : "");
      }
      for (double v : ref[0]) touching += v != 0;
    }
    EXPECT_GT(touching, 100u) << "the motion brings pairs into contact";
    EXPECT_GT(narrow.rebuilds(), wide.rebuilds());
    EXPECT_GT(wide.rebuilds(), 3u);
  }
  EXPECT_NEAR(ShortRangeContact::lattice_skin(0.9), std::sqrt(2.0) - 0.02 - 0.9,
              1e-15);  // the list at rest: 6 neighbours
  EXPECT_NEAR(ShortRangeContact::lattice_skin(1.35), std::sqrt(3.0) - 0.02 - 1.35, 1e-15);  // LAMMPS: 18
}

// The list is rebuilt when two particles may have come closer by the skin: a body that moves as a
// whole (here: every particle 0.06 spacings a step along x, with a little noise, and one half
// pushed on into the other) needs no rebuild for its common motion, and the repulsion still equals
// the brute-force sum at every step.
TEST(Contact, CommonMotionNeedsNoRebuild) {
  PdBody b = build_body(
      test::scenario(test::box_yaml(6, 4, 4, 1e-3, "gelcoat", "", "pd: {contact_distance: 0.9}", "1.5001 dx")));
  const double d0 = 0.9 * b.spacing, skin = ShortRangeContact::lattice_skin(0.9) * b.spacing;
  ShortRangeContact c(d0, skin);
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 0.002 * b.spacing);
  double largest = 0;  // the largest displacement since the start
  size_t touching = 0;
  for (int step = 0; step < 40; ++step) {
    for (size_t i = 0; i < b.n; ++i) {
      b.u[0][i] +=
          0.06 * b.spacing + N(rng) + (b.X[0][i] > 0.5 * (b.X[0].front() + b.X[0].back()) ? -0.015 * b.spacing : 0.0);
      b.u[1][i] += N(rng);
      b.u[2][i] += N(rng);
      largest = std::max(largest, std::hypot(b.u[0][i], b.u[1][i], b.u[2][i]));
    }
    PdBody p = b;
    for (int d = 0; d < 3; ++d) std::fill(p.f[d].begin(), p.f[d].end(), 0.0);
    c.compute(p);
    const auto ref = brute_force_repulsion(b, d0);
    for (int d = 0; d < 3; ++d) ASSERT_EQ(p.f[d], ref[d]) << "step " << step;
    for (double v : ref[0]) touching += v != 0;
  }
  EXPECT_GT(touching, 100u) << "the push brings pairs into contact";
  // A rebuild at every half skin of displacement would have taken about 10 (2.4 spacings in all);
  // the pairs' relative motion, 0.6 spacings plus noise, takes the first build and two or three.
  EXPECT_GT(largest, 4.5 * skin);
  EXPECT_GE(c.rebuilds(), 2u);
  EXPECT_LE(c.rebuilds(), 4u);
  std::printf("common motion: %zu list builds in 40 steps (largest displacement %.2f skins)\n", c.rebuilds(),
              largest / skin);
}

// A few particles flying far (a fragment, the material at an indenter's front) meet nothing new,
// and the list is not rebuilt for them: the movers' neighbourhoods are searched instead. On an
// 8 x 4 x 4 block at rest (a little noise), A and C fly off one end and B off the other, two
// spacings and more (the rule "two may have come closer by the skin" alone would rebuild every
// 2.5 steps); then A and C meet out in the open (movers far from their cells), and B comes back
// beside its old place, to particles it did not list. Each meeting rebuilds the list, and the
// repulsion equals the brute-force sum at every step.
TEST(Contact, FastMoversRebuildOnlyWhenTheyMeetNewParticles) {
  PdBody b = build_body(
      test::scenario(test::box_yaml(8, 4, 4, 1e-3, "gelcoat", "", "pd: {contact_distance: 0.9}", "1.5001 dx")));
  const double dx = b.spacing, d0 = 0.9 * dx;
  ShortRangeContact c(d0, ShortRangeContact::lattice_skin(0.9) * dx);
  auto at = [&](double x, double y, double z) {
    for (size_t i = 0; i < b.n; ++i)
      if (std::hypot(b.X[0][i] - b.X[0][0] - x * dx, b.X[1][i] - b.X[1][0] - y * dx, b.X[2][i] - b.X[2][0] - z * dx) <
          1e-3 * dx)
        return i;
    ADD_FAILURE() << "no particle at " << x << " " << y << " " << z;
    return size_t(0);
  };
  const size_t A = at(0, 0, 0), B = at(7, 0, 0), C = at(0, 3, 3);
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 0.001 * dx);
  size_t touching_movers = 0, rebuilds_flying = 0;
  for (int step = 0; step < 82; ++step) {
    std::array<Vec3, 3> v{};  // A, B, C this step, in spacings
    if (step < 30)
      v = {Vec3{-0.1, 0, 0}, Vec3{0.1, 0, 0}, Vec3{-0.1, 0, 0}};
    else if (step < 60)
      v = {Vec3{0, 0.1, 0}, Vec3{0, 0.1, 0}, Vec3{0, 0, step < 52 ? -0.1 : 0.0}};
    else
      v = {Vec3{}, Vec3{-0.1, 0, 0}, Vec3{}};
    double moved = 0;
    for (size_t i = 0; i < b.n; ++i) {
      Vec3 d{N(rng), N(rng), N(rng)};
      for (int k = 0; k < 3; ++k)
        if (i == std::array{A, B, C}[k]) d = dx * v[k];
      for (int a = 0; a < 3; ++a) b.u[a][i] += d[a];
      moved = std::max(moved, norm(d));
    }
    PdBody p = b;
    for (int d = 0; d < 3; ++d) std::fill(p.f[d].begin(), p.f[d].end(), 0.0);
    c.compute(p, moved);
    const auto ref = brute_force_repulsion(b, d0);
    for (int d = 0; d < 3; ++d) ASSERT_EQ(p.f[d], ref[d]) << "step " << step;
    for (size_t i : {A, B, C}) touching_movers += ref[0][i] != 0 || ref[1][i] != 0 || ref[2][i] != 0;
    if (step == 29) rebuilds_flying = c.rebuilds();
  }
  EXPECT_GT(touching_movers, 5u) << "A meets C, B meets the block";
  EXPECT_EQ(rebuilds_flying, 1u) << "flying off: the first build only";
  EXPECT_GE(c.rebuilds(), 3u) << "and one for each meeting";
  EXPECT_LE(c.rebuilds(), 4u);
  EXPECT_GT(c.mover_checks(), 20u);
  std::printf("fast movers: %zu list builds, %zu scans, %zu mover checks in 82 steps\n", c.rebuilds(),
              c.displacement_scans(), c.mover_checks());
}

// A pair of particles flung a metre away (the grid then covers the middle of the body, the far ones
// clamped into its boundary cells) still repels, exactly as the brute-force sum says.
TEST(Contact, FarFlungFragmentsStillCollide) {
  PdBody b = build_body(
      test::scenario(test::box_yaml(6, 6, 6, 1e-3, "gelcoat", "", "pd: {contact_distance: 0.9}", "1.5001 dx")));
  const double d0 = 0.9 * b.spacing;
  for (size_t i : {size_t(0), size_t(1)}) {  // 0 and 1 are neighbours along x: 0.5 dx apart out there
    b.u[0][i] = 1.0 - (b.X[0][i] - b.X[0][0]) * 0.5;
    b.u[1][i] = -0.7;
  }
  b.u[2][b.n - 1] = -0.9;  // and one more far away on its own
  ShortRangeContact c(d0, ShortRangeContact::lattice_skin(0.9) * b.spacing);
  for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
  c.compute(b);
  const auto ref = brute_force_repulsion(b, d0);
  EXPECT_NE(ref[0][0], 0.0);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(b.f[d], ref[d]);
}

// A bond longer than the kernel's bonded reach (2 spacings) is the list's pair all along: when it
// breaks and the particles then crush together, the repulsion is counted once, as brute force
// says (it was counted twice when the broken bond also joined the list's broken pairs).
TEST(Contact, ALongBrokenBondIsRepelledOnce) {
  auto sc = test::scenario(fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [1 mm, 1 mm, 3 mm]}}
  spacing: 1 mm
  horizon: 2.5 mm
  material: gelcoat
  remove: [{{type: box, min: [-1 mm, -1 mm, 1.2 mm], max: [2 mm, 2 mm, 1.8 mm]}}]
pd: {{compression: elastic}}
time: {{end: 1e-6}}
)",
                                       test::kLaminateMaterials));
  PdBody b = build_body(sc);
  ASSERT_EQ(b.n, 2u);
  ASSERT_EQ(b.bonds(), 2u);  // one bond, 2 spacings long
  const double dx = b.spacing, d0 = 0.9 * dx;
  ShortRangeContact c(d0, 2.4 * dx);  // a skin wide enough to keep the pair listed through the motion
  c.set_bonded_by_kernel(true, dx);
  const BondedContact bonded = c.bonded();
  auto forces = [&](double gap) {  // particles `gap` apart along z
    b.u[2][0] = 0.5 * (2 * dx - gap);
    b.u[2][1] = -0.5 * (2 * dx - gap);
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
    bond_forces(b, Compression::Elastic, &bonded);
    c.compute(b);
  };
  forces(2 * dx);     // at rest: the list is built with the pair in it
  forces(2.06 * dx);  // stretched: the bond breaks, no rebuild
  EXPECT_TRUE(b.bond_code[0] & kBondBroken);
  forces(0.8 * dx);  // crushed below the contact distance, still no rebuild
  EXPECT_EQ(c.rebuilds(), 1u);
  const auto ref = brute_force_repulsion(b, d0);
  ASSERT_NE(ref[2][0], 0.0);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(b.f[d], ref[d]);
}

namespace pdlee {
namespace {

// On an intact body every close pair is an intact bond, which the bond kernel repels: the list is
// empty. It stays so when the setting is made again with another spacing (the bonded reach and its
// stencil tables are recomputed, not kept from before).
TEST(Contact, AnIntactBodyLeavesTheListEmptyAfterTheSettingChanges) {
  PdBody b = build_body(test::scenario(test::box_yaml(6, 6, 6, 1e-3, "gelcoat", "")));
  const double dx = b.spacing;
  ShortRangeContact c(0.9 * dx, ShortRangeContact::lattice_skin(0.9) * dx);
  c.set_bonded_by_kernel(true, 0.5 * dx);  // a reach of 0.875 dx: no bond within it
  c.build(b);
  EXPECT_GT(c.candidate_pairs(), 0u) << "the face neighbours are in the list";
  c.set_bonded_by_kernel(true, dx);  // the nearest 26 neighbours
  c.build(b);
  EXPECT_EQ(c.candidate_pairs(), 0u);
}

}  // namespace
}  // namespace pdlee
