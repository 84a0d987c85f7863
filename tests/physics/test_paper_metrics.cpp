// The paper's metrics (section 5.2-5.3, Figs. 16, 17, 19, 20) against exact expectations: the peaks
// taken every step, the free particles' displacement, the mass conventions, the detached fragments
// and the crater depth (analysis/metrics.hpp, the Sampler of solver/observers/observer.hpp).
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/solver/observers/observer.hpp"

using namespace pdlee;

namespace {

constexpr double kDx = 1e-3;

// A 6 x 6 x 6 mm gelcoat box whose top 2 mm are pulled up at 30 m/s: bonds stretch, then break
// across z = 4 mm within the run.
std::string pulled_box(const std::string& top_extra = "") {
  return test::box_yaml(6, 6, 6, kDx, "gelcoat",
                        "  boundary: [{type: velocity, velocity: [0, 0, 30 m/s], region: {type: box, min: [-1, -1, "
                        "4 mm], max: [1, 1, 1]}},\n"
                        "             {type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]",
                        top_extra + "\ntime: {end: 3 us}", "1.5001 dx");
}

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

// A 3 x 3 x 3 gelcoat box (and `extra`) whose top layer has lost every bond by hand: the nine
// particles are removed (damage 1 > 0.8) and detached; the metrics of that state.
Sample top_layer_removed(const std::string& extra) {
  const Scenario sc = test::scenario(test::box_yaml(3, 3, 3, kDx, "gelcoat", "", extra));
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  PdBody& b = sim.body();
  test::break_bonds(b, [&](size_t i, size_t j) { return b.X[2][i] > 2e-3 || b.X[2][j] > 2e-3; });
  return sampler.take_row();
}

}  // namespace

TEST(PaperMetrics, TheKernelsStepPeaksAreTheObserversMaxima) {
  // The bond kernel's virial (summed on the way) and the second half kick's |f| against the
  // observers' pass over the same state, at every step, through the breaking of bonds (the
  // virial counts the bonds intact after the step, as observe_bonds does).
  for (const std::string failure : {"critical_stretch", "lammps"}) {
    Scenario sc = test::scenario(pulled_box("pd: {failure: " + failure + ", compression: elastic}"));
    Simulation sim(sc);
    sim.track_peaks(true);
    long broke_at = -1;
    while (sim.system().time < sc.time.end) {
      sim.step(sc.time.end);
      Fields f;
      compute_fields(sim, f);
      const Simulation::StepPeaks& p = sim.step_peaks();
      ASSERT_FALSE(std::isnan(p.von_mises));
      ASSERT_GT(p.von_mises, 0);
      EXPECT_NEAR(p.von_mises / max_of(f.von_mises), 1.0, 1e-9) << failure << " step " << sim.system().step;
      const PdBody& b = sim.body();
      double f2 = 0;
      for (size_t i = 0; i < b.n; ++i)
        f2 = std::max(f2, b.f[0][i] * b.f[0][i] + b.f[1][i] * b.f[1][i] + b.f[2][i] * b.f[2][i]);
      EXPECT_EQ(p.force, std::sqrt(f2)) << failure << " step " << sim.system().step;
      if (broke_at < 0 && sim.broken_this_run() > 0) broke_at = sim.system().step;
    }
    EXPECT_GT(broke_at, 0) << failure << ": the pull breaks bonds within the run";
  }
}

TEST(PaperMetrics, ThePeaksDoNotDependOnWhichStepsAreRows) {
  // Rows every step, every 7 and every 50 steps: the same peaks (to the rounding between the
  // kernel's and the observers' sums), while the largest row value of the sparse rows falls short.
  const Scenario sc = test::scenario(pulled_box("pd: {compression: elastic}"));
  struct Got {
    double vm, force, row_vm;
  };
  auto run = [&](long every) {
    Simulation sim(sc);
    Sampler sampler(sim, sc.damage_threshold);
    double row_vm = sampler.take_row().max_von_mises;
    while (sim.system().time < sc.time.end) {
      sim.step(sc.time.end);
      sampler.step();
      if (sim.system().step % every == 0) row_vm = std::max(row_vm, sampler.take_row().max_von_mises);
    }
    const Sample& s = sampler.take_row();
    return Got{s.peak_von_mises, s.peak_force, std::max(row_vm, s.max_von_mises)};
  };
  const Got all = run(1), seven = run(7), fifty = run(50);
  EXPECT_NEAR(all.vm / all.row_vm, 1.0, 1e-10) << "every step a row: the peak is the largest row";
  for (const Got& g : {seven, fifty}) {
    EXPECT_NEAR(g.vm / all.vm, 1.0, 1e-10);
    EXPECT_NEAR(g.force / all.force, 1.0, 1e-12);
  }
  EXPECT_LT(fifty.row_vm, 0.999 * all.vm) << "the rows alone miss the peak (else this test shows nothing)";
}

TEST(PaperMetrics, TheFreeParticlesMeanDisplacementLeavesTheClampedOnesOut) {
  // Every free particle displaced by exactly a, every clamped one (z < 1 mm, the bottom layer) by
  // 5 a (by hand; the step would hold them at 0): the free mean is a, the mean over all particles is not.
  const Scenario sc = test::scenario(
      test::box_yaml(4, 4, 4, kDx, "gelcoat",
                     "  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]"));
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  PdBody& b = sim.body();
  const double a = 1e-6;
  size_t clamped = 0;
  for (size_t i = 0; i < b.n; ++i) {
    const bool held = b.X[2][i] < 1e-3;
    clamped += held;
    b.u[0][i] = (held ? 5 : 1) * a * 0.6;  // |(0.6, 0.8) x| = x
    b.u[1][i] = (held ? 5 : 1) * a * 0.8;
    b.u[2][i] = 0;
  }
  ASSERT_EQ(clamped, 16u);
  ASSERT_EQ(sim.clamped().size(), 16u);
  const Sample& s = sampler.take_row();
  EXPECT_NEAR(s.mean_displacement_free / a, 1.0, 1e-12);
  EXPECT_NEAR(s.mean_displacement / ((48 * a + 16 * 5 * a) / 64), 1.0, 1e-12);
}

TEST(PaperMetrics, TheAttachedMeanDisplacementLeavesTheDebrisOut) {
  // A 4 x 4 x 4 mm box, its bottom layer clamped, its top layer cut free by hand (16 particles of
  // debris). Every attached particle (the 32 between) displaced by exactly a, the clamped ones by
  // 5 a, the debris by 1 m: the attached mean is a, while the free mean counts the debris; moving
  // the debris ten times as far changes the free mean, not the attached one.
  const Scenario sc = test::scenario(test::box_yaml(
      4, 4, 4, kDx, "gelcoat",
      "  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]", "", "1.5001 dx"));
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  PdBody& b = sim.body();
  auto top = [&](size_t i) { return b.X[2][i] > 3e-3; };
  test::break_bonds(b, [&](size_t i, size_t j) { return top(i) != top(j); });
  const double a = 1e-6;
  auto place = [&](double debris) {
    for (size_t i = 0; i < b.n; ++i) {
      const double m = top(i) ? debris : b.X[2][i] < 1e-3 ? 5 * a : a;
      b.u[0][i] = 0.6 * m;  // |(0.6, 0, 0.8) m| = m
      b.u[1][i] = 0;
      b.u[2][i] = 0.8 * m;
    }
  };
  place(1.0);
  const Sample s = sampler.take_row();
  ASSERT_EQ(s.detached_particles, 16u);
  EXPECT_NEAR(s.mean_displacement_attached / a, 1.0, 1e-12);
  EXPECT_NEAR(s.mean_displacement_free / ((32 * a + 16 * 1.0) / 48), 1.0, 1e-12);
  place(10.0);
  const Sample far = sampler.take_row();
  EXPECT_NEAR(far.mean_displacement_attached / a, 1.0, 1e-12) << "the debris does not count";
  EXPECT_NEAR(far.mean_displacement_free / s.mean_displacement_free, (32 * a + 160) / (32 * a + 16), 1e-12);
  // and the attached particles' kinetic energy: the debris's velocity does not count either
  for (size_t i = 0; i < b.n; ++i) b.v[2][i] = top(i) ? 100.0 : b.X[2][i] < 1e-3 ? 0.0 : 2.0;
  EXPECT_NEAR(sampler.take_row().kinetic_energy_attached / (32 * 0.5 * b.mass[0] * 4.0), 1.0, 1e-12);
  // a particle of the middle left with one bond (damage above 0.8: removed, though still
  // attached) moved far and fast does not count either: 31 attached particles at a
  const size_t lone = [&] {
    for (size_t i = 0; i < b.n; ++i)
      if (!top(i) && b.X[2][i] > 2e-3 && b.X[0][i] < 1e-3 && b.X[1][i] < 1e-3) return i;
    return b.n;
  }();
  ASSERT_LT(lone, b.n);
  uint32_t keep = UINT32_MAX;  // (its first bond the cut left)
  for (uint32_t k = b.bond_offset[lone]; k < b.bond_offset[lone + 1] && keep == UINT32_MAX; ++k)
    if (!(b.bond_code[k] & kBondBroken)) keep = b.partner(lone, k);
  ASSERT_NE(keep, UINT32_MAX);
  test::break_bonds(b, [&](size_t i, size_t j) { return (i == lone && j != keep) || (j == lone && i != keep); });
  b.u[0][lone] = 0.6 * 10.0;
  b.u[2][lone] = 0.8 * 10.0;
  b.v[2][lone] = 1000.0;
  Sampler again(sim, sc.damage_threshold);  // (a sampler's fields are those of its first look at a step)
  const Sample r = again.take_row();
  ASSERT_EQ(r.detached_particles, 16u);
  ASSERT_EQ(r.removed_particles, 1u) << "the lone particle (the debris keeps most of its bonds)";
  EXPECT_NEAR(r.mean_displacement_attached / a, 1.0, 1e-12);
  EXPECT_NEAR(r.kinetic_energy_attached / (31 * 0.5 * b.mass[0] * 4.0), 1.0, 1e-12);
}

TEST(PaperMetrics, TheProjectedDisplacementFliesTheDebrisOnAtTheirCentreOfMass) {
  // The box of the test above, its top layer cut free and lifted by h = 2 spacings: the 16
  // particles of debris fly up at v and spin (their halves at -+w along x). Projected to
  // time.end T = 1 us from t = 0, each is at h + v T (the spin left out): the free mean is
  // 16 (h + v T) / 48, the attached particles at rest; with the debris at rest, or flying back
  // down, it is the free mean itself. Two separate fragments keep their own velocities; one with
  // a net force on it (touching something) stays where it is.
  const Scenario sc = test::scenario(test::box_yaml(
      4, 4, 4, kDx, "gelcoat",
      "  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]", "", "1.5001 dx"));
  ASSERT_NEAR(sc.time.end, 1e-6, 1e-18);
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  PdBody& b = sim.body();
  auto top = [&](size_t i) { return b.X[2][i] > 3e-3; };
  test::break_bonds(b, [&](size_t i, size_t j) { return top(i) != top(j); });
  const double h = 2 * kDx, v = 30, w = 50, T = sc.time.end;
  for (size_t i = 0; i < b.n; ++i)
    if (top(i)) b.u[2][i] = h;
  const double lifted = 16 * h / 48;
  EXPECT_NEAR(sampler.take_row().mean_displacement_free_projected / lifted, 1.0, 1e-12) << "nothing moves";
  for (size_t i = 0; i < b.n; ++i)
    if (top(i)) {
      b.v[0][i] = b.X[0][i] > 2e-3 ? w : -w;
      b.v[2][i] = -v;
    }
  EXPECT_NEAR(sampler.take_row().mean_displacement_free_projected / lifted, 1.0, 1e-12) << "flying back: stays";
  for (size_t i = 0; i < b.n; ++i)
    if (top(i)) b.v[2][i] = v;
  const Sample s = sampler.take_row();
  EXPECT_NEAR(s.mean_displacement_free / lifted, 1.0, 1e-12);
  EXPECT_NEAR(s.mean_displacement_free_projected / (16 * (h + v * T) / 48), 1.0, 1e-12);
  // cut the debris in two along x = 2 mm and send the halves apart at -+w: each at |(-+w T, 0, h + v T)|
  test::break_bonds(b,
                    [&](size_t i, size_t j) { return top(i) && top(j) && (b.X[0][i] > 2e-3) != (b.X[0][j] > 2e-3); });
  const Sample two = sampler.take_row();
  ASSERT_EQ(two.detached_particles, 16u);
  const double apart = std::hypot(w * T, h + v * T);
  EXPECT_NEAR(two.mean_displacement_free_projected / (16 * apart / 48), 1.0, 1e-12);
  // a net force on one half (something touches it): that half is not in flight and stays
  for (size_t i = 0; i < b.n; ++i)
    if (top(i) && b.X[0][i] > 2e-3 && b.X[1][i] < 1e-3) b.f[2][i] = 1e-3;
  EXPECT_NEAR(sampler.take_row().mean_displacement_free_projected / ((8 * apart + 8 * h) / 48), 1.0, 1e-12);
}

TEST(PaperMetrics, TheFreeDisplacementIsAveragedOverTheWindow) {
  // A free box moving at v: |u| = v t, whose average over the last w of [0, T] is v T (1 - w/2).
  const double v = 2.0, w = 0.25;
  const Scenario sc = test::scenario(test::box_yaml(
      3, 3, 3, kDx, "gelcoat", "  initial_velocity: [{type: uniform, velocity: [0, 2 m/s, 0], region: {type: all}}]",
      fmt::format("metrics: {{average_window: {}}}\ntime: {{end: 400 us}}", w)));
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  while (sim.system().time < sc.time.end) {
    sim.step(sc.time.end);
    sampler.step();
  }
  const Sample& s = sampler.take_row();
  const double T = sim.system().time, dt = sim.time_step().dt, t0 = (1 - w) * sc.time.end;
  EXPECT_NEAR(s.mean_displacement_free, v * T, 1e-12 * v * T);
  // each step's value times its length (the part inside the window): within v dt of the
  // integral's v (t0 + T) / 2; over the whole run it would be v T / 2
  ASSERT_LT(dt, 0.02 * w * T);
  EXPECT_NEAR(s.mean_displacement_free_average, v * (t0 + T) / 2, v * dt);
}

TEST(PaperMetrics, TheSphereMassConventionIsPiOverSixOfTheCell) {
  // Break every bond of the top layer of a 3 x 3 x 3 box by hand: removed (damage 1 > 0.8) and
  // detached are the same nine particles, of mass rho dx^3 each (cell, and particle with pd.mass: cell) or
  // rho pi/6 dx^3 (sphere).
  const double cell = 1400 * kDx * kDx * kDx * 9;
  const Sample c = top_layer_removed("metrics: {mass: cell}"), s = top_layer_removed("metrics: {mass: sphere}"),
               p = top_layer_removed("");
  EXPECT_EQ(c.removed_particles, 9u);
  EXPECT_EQ(c.detached_particles, 9u);
  EXPECT_NEAR(c.mass_removed / cell, 1.0, 1e-12);
  EXPECT_NEAR(s.mass_removed / c.mass_removed, std::numbers::pi / 6, 1e-12);
  EXPECT_NEAR(s.detached_mass / c.detached_mass, std::numbers::pi / 6, 1e-12);
  EXPECT_NEAR(p.mass_removed / cell, 1.0, 1e-12);
  const Sample ps = top_layer_removed("pd: {mass: sphere}");
  EXPECT_NEAR(ps.mass_removed / s.mass_removed, 1.0, 1e-12) << "particle follows pd.mass";
}

TEST(PaperMetrics, ErosionRatioIsTheRemovedMassOverTheGrainsMass) {
  // Section 3.2's erosion rate: the nine particles of the top layer of a 3 x 3 x 3 box removed by
  // hand, two grains (1 and 2 mm, rho 2540) far away; erosion_ratio = mass_removed in the
  // metrics.mass convention (sphere: rho pi/6 dx^3 each) over the grains' total mass 4/3 pi rho
  // (r1^3 + r2^3); 0 without grains.
  const Sample s = top_layer_removed(R"(impactors:
  - {material: glass_epoxy, diameter: 1 mm, position: [20 mm, 20 mm, 20 mm]}
  - {material: glass_epoxy, diameter: 2 mm, position: [-20 mm, -20 mm, 20 mm]}
metrics: {mass: sphere})");
  const double removed = 9 * 1400 * std::numbers::pi / 6 * kDx * kDx * kDx;
  const double grains = 2540 * 4.0 / 3.0 * std::numbers::pi * (std::pow(0.5e-3, 3) + std::pow(1e-3, 3));
  EXPECT_EQ(s.removed_particles, 9u);
  EXPECT_NEAR(s.mass_removed / removed, 1.0, 1e-12);
  EXPECT_NEAR(s.erosion_ratio / (removed / grains), 1.0, 1e-12);
  const Sample none = top_layer_removed("");
  EXPECT_EQ(none.removed_particles, 9u);
  EXPECT_EQ(none.erosion_ratio, 0.0);
}

TEST(PaperMetrics, DetachedMassIsWhatNoLongerHangsOnTheBody) {
  // A 6 x 6 x 6 box, horizon 1.5 dx; every bond across z = 2 mm cut frees the bottom 2 mm (72
  // particles) from the top 4 mm (144): without clamps the smaller piece is the fragment; with the
  // bottom clamped, the top one. One bond left frees nothing.
  auto detached = [](const std::string& boundary, bool leave_one) {
    const Scenario sc = test::scenario(test::box_yaml(6, 6, 6, kDx, "gelcoat", boundary, "", "1.5001 dx"));
    Simulation sim(sc);
    Sampler sampler(sim, sc.damage_threshold);
    EXPECT_EQ(sampler.take_row().detached_particles, 0u) << "intact";
    PdBody& b = sim.body();
    test::break_bonds(b, [&](size_t i, size_t j) {
      if ((b.X[2][i] > 2e-3) == (b.X[2][j] > 2e-3)) return false;
      // (leave_one: the vertical bond of the corner column stays, in both rows)
      return !(leave_one && b.X[0][i] == b.X[0][j] && b.X[1][i] == b.X[1][j] && b.X[0][i] < 1e-3 && b.X[1][i] < 1e-3);
    });
    const Sample& s = sampler.take_row();
    return std::pair{s.detached_particles, s.detached_mass};
  };
  const double m = 1400 * kDx * kDx * kDx;
  const auto free = detached("", false);
  EXPECT_EQ(free.first, 72u);
  EXPECT_NEAR(free.second / (72 * m), 1.0, 1e-12);
  const auto held =
      detached("  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]", false);
  EXPECT_EQ(held.first, 144u);
  EXPECT_EQ(detached("", true).first, 0u);
}

TEST(PaperMetrics, CraterDepthFollowsTheDamagedParticlesFromTheSurface) {
  // An 8 x 8 x 8 box (impact surface z = 8 mm, top layer depth 0.5 mm): a column of three removed
  // particles under the surface is a crater 3 mm deep; a removed particle diagonally below it
  // (a neighbour within the 1.5 dx horizon) deepens it to 4 mm; one deeper but not joined to it
  // does not count, nor does damage at or below the threshold.
  const Scenario sc = test::scenario(test::box_yaml(8, 8, 8, kDx, "gelcoat", "", "", "1.5001 dx"));
  const PdBody b = build_body(sc);
  std::vector<double> damage(b.n, 0.0);
  auto at = [&](int x, int y, int z) {
    for (size_t i = 0; i < b.n; ++i)
      if (std::abs(b.X[0][i] - (x + 0.5) * kDx) < 1e-9 && std::abs(b.X[1][i] - (y + 0.5) * kDx) < 1e-9 &&
          std::abs(b.X[2][i] - (z + 0.5) * kDx) < 1e-9)
        return i;
    ADD_FAILURE() << "no particle at " << x << " " << y << " " << z;
    return size_t(0);
  };
  ASSERT_NEAR(b.depth[at(3, 3, 7)], 0.5e-3, 1e-12);
  EXPECT_EQ(crater_depth(b, damage, 0.8), 0.0);
  damage[at(3, 3, 2)] = 1.0;  // deep, alone: no crater
  EXPECT_EQ(crater_depth(b, damage, 0.8), 0.0);
  for (int z : {7, 6, 5}) damage[at(3, 3, z)] = 0.9;
  EXPECT_NEAR(crater_depth(b, damage, 0.8), 3e-3, 1e-12);
  damage[at(4, 3, 4)] = 0.8;  // at the threshold: not removed
  EXPECT_NEAR(crater_depth(b, damage, 0.8), 3e-3, 1e-12);
  damage[at(4, 3, 4)] = 0.81;
  EXPECT_NEAR(crater_depth(b, damage, 0.8), 4e-3, 1e-12);
}
