// The DEM pair law and its use in the solver: LAMMPS `pair granular` side by side, the clipped
// restitution map and its inversion, rolling resistance, the cell-list contact search, impulse
// balance and the N_k readings, and the adaptive time step.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "helpers.hpp"
#include "pdlee/dem/contact_law.hpp"
#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

namespace {

// One row of tests/compat/dem/lammps_dem_collisions.csv.
std::vector<std::map<std::string, double>> lammps_cases() {
  std::ifstream in(std::string(PDLEE_SOURCE_DIR) + "/tests/compat/dem/lammps_dem_collisions.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cols.push_back(c);
  }
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::map<std::string, double> r;
    std::string c;
    for (size_t k = 0; std::getline(ss, c, ','); ++k)
      if (k > 0) r[cols[k]] = std::stod(c);  // column 0 is the case name
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(Dem, TwoSphereCollisionsMatchLammpsPairGranular) {
  // LAMMPS 29Sep2021 (Debian 20220106): pair granular hertz/material, tangential mindlin NULL 1 mu,
  // damping tsuji, explicit i-j coefficients (deck and numbers: tests/compat/dem). pdlee with
  // contact.damping: tsuji_lammps2021 and tangential: mindlin_lammps2021, the same start, the same
  // step: within 1%.
  const auto rows = lammps_cases();
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& L : rows) {
    const double R = 1e-3, gap = 2e-8, vn = L.at("vn"), vt = L.at("vt");
    auto yaml = fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
target:
  shape: {{type: box, min: [1, 1, 1], max: [1.001, 1.001, 1.001]}}
  spacing: 1 mm
  material: sand
impactors:
  - {{material: sand, diameter: 2 mm, position: [{:.17g}, 0, 0], velocity: [{:.17g}, {:.17g}, 0]}}
  - {{material: sand, diameter: 2 mm, position: [{:.17g}, 0, 0], velocity: [{:.17g}, {:.17g}, 0]}}
contact: {{damping: tsuji_lammps2021, tangential: mindlin_lammps2021, clip_attraction: false,
          restitution: {}, friction: {}}}
time: {{end: 8 us, step: {}}}
)",
                            -(R + 0.5 * gap), 0.5 * vn, 0.5 * vt, R + 0.5 * gap, -0.5 * vn, -0.5 * vt, L.at("e_input"),
                            L.at("mu"), L.at("dt"));
    Scenario sc = test::scenario(yaml);
    Simulation sim(sc);
    const auto& sp = sim.system().spheres;
    double peak = 0, overlap = 0, t_in = -1, t_out = -1, d_old = -gap, t_old = 0;
    double vn_out = 0;
    while (sim.system().time < 8e-6 && t_out < 0) {
      sim.step();
      const Vec3 d = sp[0].x - sp[1].x;
      const double delta = 2 * R - norm(d), t = sim.system().time;
      if (delta > 0) {
        if (t_in < 0) t_in = t_old + (t - t_old) * (-d_old) / (delta - d_old);  // zero crossing, linear
        const Vec3 n = normalized(d);
        peak = std::max(peak, dot(sp[0].force, n));
        overlap = std::max(overlap, delta);
      } else if (t_in >= 0) {
        t_out = t_old + (t - t_old) * d_old / (d_old - delta);
        vn_out = dot(sp[0].v - sp[1].v, normalized(d));
      }
      d_old = delta;
      t_old = t;
    }
    ASSERT_GT(t_out, 0);
    const std::string what = fmt::format("e = {}, vt/vn = {}", L.at("e_input"), vt / vn);
    std::printf(
        "%s: duration %.6g (LAMMPS %.6g), peak %.6g N (%.6g), rebound vn %.6g (%.6g), vt %.6g (%.6g), spin %.6g / %.6g "
        "(%.6g)\n",
        what.c_str(), t_out - t_in, L.at("contact_duration"), peak, L.at("peak_normal_force"), vn_out,
        L.at("rebound_vn"), sp[0].v.y - sp[1].v.y, L.at("rebound_vt"), sp[0].omega.z, sp[1].omega.z, L.at("spin1"));
    EXPECT_NEAR((t_out - t_in) / L.at("contact_duration"), 1.0, 0.01) << what;
    EXPECT_NEAR(peak / L.at("peak_normal_force"), 1.0, 0.01) << what;
    EXPECT_NEAR(overlap / L.at("peak_overlap"), 1.0, 0.01) << what;
    EXPECT_NEAR(vn_out / L.at("rebound_vn"), 1.0, 0.01) << what;
    if (vt > 0) {
      EXPECT_NEAR((sp[0].v.y - sp[1].v.y) / L.at("rebound_vt"), 1.0, 0.01) << what;
      EXPECT_NEAR(sp[0].omega.z / L.at("spin1"), 1.0, 0.01) << what;
      EXPECT_NEAR(sp[1].omega.z / L.at("spin2"), 1.0, 0.01) << what;
    } else {
      EXPECT_LT(std::abs(sp[0].v.y - sp[1].v.y), 1e-12) << what;
      EXPECT_LT(std::abs(sp[0].omega.z), 1e-9) << what;
    }
  }
}

namespace {

// Normal impact with the pair law alone (friction off): velocity Verlet, 2000 steps per contact.
double measured_restitution(const ContactLaw& law, double v) {
  const double R = 1e-3, m = 2650 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  PairProps p{HertzNormal::effective_modulus(90e9, 0.2, 7e9, 0.33), 1e9, R, m};
  HertzNormal h{p.Estar, R, m};
  const double dt = h.contact_time(v) / 2000;
  double x = 0, vel = v, f = 0;
  Vec3 xi;
  for (int s = 0; s < 1000000; ++s) {
    vel -= 0.5 * dt * f / m;
    x += dt * vel;
    auto fn = [&](const auto& l) { return l.evaluate(p, x, {0, 0, 1}, {0, 0, vel}, xi, dt).fn; };
    f = x > 0 ? law.visit(fn) : 0.0;
    vel -= 0.5 * dt * f / m;
    if (x <= 0 && vel < 0) return -vel / v;
  }
  return 0;
}

}  // namespace

TEST(Dem, ClippedRestitutionIsInverted) {
  // The F_n >= 0 clip alone turns 0.3 / 0.5 / 0.7 / 0.9 into 0.397 / 0.550 / 0.718 / 0.902
  // (method.md); with clip_attraction pdlee inverts that map, so the obtained e is the input (1%).
  const double in[] = {0.3, 0.5, 0.7, 0.9}, out[] = {0.397, 0.550, 0.718, 0.902};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(RestitutionDamping::clipped_restitution(in[k]), out[k], 0.0015) << in[k];
    EXPECT_NEAR(RestitutionDamping::clipped_restitution(RestitutionDamping::invert_clipped(in[k])), in[k], 1e-6);
    ContactSpec c;
    c.restitution = in[k];
    c.friction = 0;
    c.clip_attraction = true;
    const ContactLaw law(c);
    c.clip_attraction = false;
    const ContactLaw plain(c);
    for (double v : {1.0, 70.0}) {
      EXPECT_NEAR(measured_restitution(law, v) / in[k], 1.0, 0.01)
          << "clipped, inverted: e = " << in[k] << " v = " << v;
      EXPECT_NEAR(measured_restitution(plain, v) / in[k], 1.0, 0.01) << "unclipped: e = " << in[k] << " v = " << v;
    }
  }
}

TEST(Dem, RollingResistanceSlowsTheSpinByItsImpulse) {
  // A spinning grain hits a wall head-on (no friction): the rolling torque mu_r R* F_n takes
  // mu_r R J_n / I off the spin about the tangential axis, J_n = m (v_out - v_in); the spin about
  // the normal (twisting) is left alone. Attraction is clipped: the torque acts on F_n > 0 only.
  const std::string yaml = test::grain_on_wall_yaml(
      "position: [0, 0, 1.0001 mm], velocity: [0, 0, -10 m/s], spin: [3000, 0, 500]",
      "restitution: 0.7, friction: 0, rolling: constant_torque, rolling_friction: 0.05, clip_attraction: true",
      "end: 20 us, step: 5e-9 s");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  while (sim.system().time < sc.time.end) sim.step();
  const double Jn = s.mass * (s.v.z - (-10.0));
  ASSERT_GT(s.v.z, 6.9);  // rebounded with e = 0.7
  const double expect = 3000 - 0.05 * 1e-3 * Jn / s.inertia;
  EXPECT_NEAR(s.omega.x / expect, 1.0, 1e-9);
  EXPECT_GT(3000 - s.omega.x, 100);  // the effect is large enough to mean something
  EXPECT_EQ(s.omega.z, 500);
  EXPECT_EQ(s.omega.y, 0);
}

TEST(Dem, CellListFindsExactlyTheBruteForcePairs) {
  // Random displacements of a PD block and random spheres wandering through it: after every force
  // call the touching pairs equal those of a search over all particles, with and without rebuilds.
  Scenario sc = test::scenario(
      test::box_yaml(14, 12, 10, 1e-3, "gelcoat", "",
                     "impactors:\n  - {material: gelcoat, diameter: 1 mm, position: [0, 0, 0.1]}\ntime: {end: 1e-6}"));
  PdBody b = build_body(sc);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  for (int d = 0; d < 3; ++d)
    for (size_t i = 0; i < b.n; ++i) b.u[d][i] = (U(rng) - 0.5) * 0.6e-3;
  std::vector<Sphere> spheres(5);
  for (auto& s : spheres) {
    s.radius = 0.3e-3 + 2.7e-3 * U(rng);
    s.mass = 1e-6;
    s.inertia = 1e-13;
    s.x = {14e-3 * U(rng), 12e-3 * U(rng), 10e-3 * U(rng)};
  }
  SpherePdContact c(sc, b, std::vector<int>(spheres.size(), 0));
  size_t checked = 0;
  for (int it = 0; it < 200; ++it) {
    // mostly small moves (lists reused), now and then a jump (rebuild)
    const double step = it % 17 == 0 ? 2e-3 : 0.02e-3;
    for (auto& s : spheres) s.x += step * Vec3{U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5};
    for (int d = 0; d < 3; ++d)
      for (size_t i = 0; i < b.n; ++i) b.u[d][i] += (U(rng) - 0.5) * 0.004e-3;
    for (auto& s : spheres) s.force = s.torque = Vec3{};
    c.compute(b, spheres, 1e-9);
    const auto fast = c.touching_pairs(), brute = SpherePdContact::touching_pairs_brute_force(b, spheres);
    ASSERT_EQ(fast, brute) << "iteration " << it;
    checked += brute.size();
  }
  EXPECT_GT(checked, 1000u);      // the spheres did touch many particles
  EXPECT_LT(c.rebuilds(), 150u);  // and the lists were reused
  EXPECT_GE(c.rebuilds(), 12u);   // and rebuilt at least at every jump
}

TEST(Dem, ObliqueGrainSlidesOnAWallAsTheoryPredicts) {
  // Through the solver: a 2 mm grain hits a gelcoat wall at v_n = 1, v_t = 3 m/s (gross sliding:
  // v_t/v_n > 7/2 mu (1 + e)), e = 0.5, mu = 0.3. Delta v_t = mu (1 + e_measured) v_n (1%); spin =
  // integral of (R - delta/2) |F_t| dt / I (1e-9, with velocity Verlet's weights) = 5 Delta v_t / (2R)
  // (1%, delta/R = 0.5%); |F_t| <= mu F_n at every step. The normal force never pulls (the default
  // clip_attraction), so the normal impulse is the integral of the force the friction is capped by.
  const std::string yaml = test::grain_on_wall_yaml("position: [0, 0, 1.00001 mm], velocity: [3 m/s, 0, -1 m/s]",
                                                    "restitution: 0.5, friction: 0.3", "end: 30 us, step: 1e-9 s");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  const double R = s.radius, dt = sim.time_step().dt;
  double lever_impulse = 0, max_ratio = 0, max_delta = 0;
  auto lever_ft = [&] {
    const double delta = R - s.x.z;
    if (delta <= 0) return 0.0;
    max_delta = std::max(max_delta, delta);
    const double fn = s.force.z, ft = std::hypot(s.force.x, s.force.y);
    if (fn > 0) max_ratio = std::max(max_ratio, ft / fn);
    return (R - 0.5 * delta) * ft;
  };
  lever_impulse += 0.5 * dt * lever_ft();
  while (sim.system().time < sc.time.end) {
    sim.step();
    lever_impulse += dt * lever_ft();
  }
  lever_impulse -= 0.5 * dt * lever_ft();
  const double e = s.v.z / 1.0, dvt = 3 - s.v.x;
  std::printf(
      "e %.4f, dvt %.5g (mu (1+e) vn = %.5g), spin %.6g (lever impulse / I %.6g, 5 dvt/(2R) %.6g), max |Ft|/Fn %.6g, "
      "delta/R %.3g\n",
      e, dvt, 0.3 * (1 + e), s.omega.y, lever_impulse / s.inertia, 5 * dvt / (2 * R), max_ratio, max_delta / R);
  EXPECT_NEAR(e, 0.5, 0.005);
  EXPECT_NEAR(dvt / (0.3 * (1 + e) * 1.0), 1.0, 0.01);
  EXPECT_NEAR(std::abs(s.omega.y) / (lever_impulse / s.inertia), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(s.omega.y) / (5 * dvt / (2 * R)), 1.0, 0.01);
  EXPECT_LT(max_delta / R, 0.01);
  EXPECT_LE(max_ratio, 0.3 * (1 + 1e-12));
}

TEST(Dem, AveragingReadingsScaleBothSidesOfEveryPair) {
  // Eq. 10-11's 1/N_k. A grain resting on four top particles of a block (N = 4 per sphere):
  // reading B (particles_per_sphere) gives the sphere the mean pair force, a quarter of reading
  // A's sum, and each particle a quarter of its pair force. Two grains on one particle: reading A
  // (spheres_per_particle) gives each pair half its force. Action and reaction stay exact.
  auto forces = [](const char* averaging, std::vector<Vec3> centres) {
    Scenario sc = test::scenario(
        test::box_yaml(6, 6, 3, 1e-3, "gelcoat", "",
                       fmt::format("contact: {{averaging: {}, friction: 0}}\ntime: {{end: 1e-6}}", averaging)));
    PdBody b = build_body(sc);
    std::vector<Sphere> spheres;
    for (const Vec3& c : centres) {
      Sphere s;
      s.radius = 1e-3;
      s.mass = 1e-5;
      s.inertia = 4e-12;
      s.x = c;
      spheres.push_back(s);
    }
    SpherePdContact c(sc, b, std::vector<int>(spheres.size(), 0));
    c.compute(b, spheres, 1e-9);
    Vec3 on_pd;
    for (const auto& [i, f] : c.particle_forces()) on_pd += f;
    return std::tuple{spheres, c.particle_forces(), on_pd, c.touching_pairs().size()};
  };
  const double z = 2.5e-3 + std::sqrt(1.45e-3 * 1.45e-3 - 0.5e-6);  // 1.45 mm from the four (2.5|3.5, 2.5|3.5, 2.5) mm
  const auto [sa, pa, ta, na] = forces("spheres_per_particle", {{3e-3, 3e-3, z}});
  const auto [sb, pb, tb, nb] = forces("particles_per_sphere", {{3e-3, 3e-3, z}});
  ASSERT_EQ(na, 4u);
  ASSERT_EQ(nb, 4u);
  EXPECT_GT(sa[0].force.z, 1.0);
  EXPECT_NEAR(sb[0].force.z, 0.25 * sa[0].force.z, 1e-12 * sa[0].force.z);
  for (size_t k = 0; k < pa.size(); ++k)
    EXPECT_NEAR(norm(pb[k].second - 0.25 * pa[k].second), 0.0, 1e-12 * norm(pa[k].second));
  EXPECT_NEAR(norm(tb + sb[0].force), 0.0, 1e-12 * norm(tb));  // the particles take exactly what the sphere gives
  // two grains on the corner particle (0.5, 0.5, 2.5) mm, touching only it and not each other
  const Vec3 p{0.5e-3, 0.5e-3, 2.5e-3};
  const Vec3 c1 = p + 1.45e-3 * normalized(Vec3{-1, 0.2, 0.6}), c2 = p + 1.45e-3 * normalized(Vec3{0.2, -1, 0.6});
  const auto [s2a, p2a, t2a, n2a] = forces("spheres_per_particle", {c1, c2});
  const auto [s1, p1, t1, n1] = forces("spheres_per_particle", {c1});
  ASSERT_EQ(n1, 1u);
  ASSERT_EQ(n2a, 2u);
  EXPECT_NEAR(norm(s2a[0].force - 0.5 * s1[0].force), 0.0, 1e-12 * norm(s1[0].force));
  EXPECT_NEAR(norm(t2a + s2a[0].force + s2a[1].force), 0.0, 1e-12 * norm(t2a));
}
