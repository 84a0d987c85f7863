// The grain's emergent restitution (ImpactorLog::rebound: e_n, e_t, speed ratio, summary.json
// impactors[]) against closed forms, and contact.restitution_of: grain (the damping of a grain's
// sphere-PD contacts shared among them, SpherePdContact::compute_with) on an elastic block.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "pdlee/analysis/impactors.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {
namespace {

// Steps until the first grain has been free of contact for `after` steps (or the end), updating the
// impactor log as the run loop does; returns its rebound report.
ImpactorLog::Rebound run_to_rebound(Simulation& sim, int after = 20) {
  ImpactorLog log(sim, "");
  int free_steps = 0;
  const double t_end = sim.scenario().time.end;
  while (sim.system().time < t_end * (1 - 1e-12) && free_steps < after) {
    sim.step(t_end);
    log.update(sim);
    const auto& t = log.tracks()[0];
    free_steps = t.contacts > 0 && !t.touching ? free_steps + 1 : 0;
  }
  return ImpactorLog::rebound(log.tracks()[0]);
}

// A 2 mm sand grain (test::grains_yaml) on the gelcoat wall z = 0, starting 1 um above it.
std::string wall_shot(double vx, double vz, const std::string& contact, const std::string& time) {
  return test::grain_on_wall_yaml(fmt::format("position: [0, 0, 1.001e-3], velocity: [{}, 0, {}]", vx, vz), contact,
                                  time);
}

TEST(Restitution, WallReboundReadsTheInputRestitution) {
  // A sphere on a wall has R* = R_s and m* = m_s: the restitution damping gives back e exactly
  // (Eq. 10; test_dem.cpp to 1%). The report must read it: e_n = speed ratio = e (1%), no e_t for a
  // shot along the normal, and the mean contact normal of the first contact is the wall's (1e-12).
  for (const double e : {0.5, 0.8}) {
    const Scenario sim_sc =
        test::scenario(wall_shot(0, -1, fmt::format("restitution: {}, friction: 0.3", e), "end: 40 us"));
    Simulation sim(sim_sc);
    const auto r = run_to_rebound(sim);
    std::printf("wall, e = %.1f: e_n %.5f, speed ratio %.5f\n", e, r.e_n, r.speed_ratio);
    ASSERT_EQ(r.status, "rebounded");
    EXPECT_NEAR(r.e_n / e, 1.0, 0.01);
    EXPECT_NEAR(r.speed_ratio / r.e_n, 1.0, 1e-12);
    EXPECT_TRUE(std::isnan(r.e_t));
    EXPECT_NEAR(r.normal.z, 1.0, 1e-12);
    EXPECT_NEAR(std::hypot(r.normal.x, r.normal.y), 0.0, 1e-12);
  }
}

TEST(Restitution, ObliqueWallShotSeparatesNormalAndTangential) {
  // 45 degrees onto the wall, v_t = v_n = 1 m/s, e = 0.5, mu = 0.1: gross sliding (v_t / v_n = 1 >
  // 7/2 mu (1 + e) = 0.525), so the friction impulse is mu times the normal one, m (1 + e) v_n, and
  // e_t = 1 - mu (1 + e) v_n / v_t = 0.85 (1%: the Mindlin spring sticks for a few steps where the
  // contact begins); e_n = 0.5 (1%); the speed ratio is sqrt((e_n^2 + e_t^2) / 2) (1e-12). Measured
  // along the line of flight the same rebound would read (e_n - e_t) / 2 < 0: why e_n and e_t are
  // reported apart.
  const Scenario sim_sc = test::scenario(wall_shot(1, -1, "restitution: 0.5, friction: 0.1", "end: 40 us"));
  Simulation sim(sim_sc);
  const auto r = run_to_rebound(sim);
  std::printf("oblique wall shot: e_n %.5f, e_t %.5f, speed ratio %.5f\n", r.e_n, r.e_t, r.speed_ratio);
  ASSERT_EQ(r.status, "rebounded");
  EXPECT_NEAR(r.e_n, 0.5, 0.005);
  EXPECT_NEAR(r.e_t, 1 - 0.1 * 1.5, 0.0085);
  EXPECT_NEAR(r.speed_ratio, std::sqrt(0.5 * (r.e_n * r.e_n + r.e_t * r.e_t)), 1e-12);
}

TEST(Restitution, StillInContactAtTheEndIsNotARebound) {
  // The run ends mid-contact (the Hertz contact at 1 m/s lasts about 11 us): no numbers, a status.
  const Scenario sim_sc = test::scenario(wall_shot(0, -1, "restitution: 0.5, friction: 0.3", "end: 5 us"));
  Simulation sim(sim_sc);
  const auto r = run_to_rebound(sim);
  EXPECT_EQ(r.status, "in_contact");
  EXPECT_TRUE(std::isnan(r.e_n) && std::isnan(r.e_t) && std::isnan(r.speed_ratio));
  const Scenario none_sc = test::scenario(wall_shot(0, 1, "restitution: 0.5", "end: 1 us"));
  Simulation none(none_sc);  // flies away
  EXPECT_EQ(run_to_rebound(none).status, "no_contact");
}

TEST(Restitution, GrainReadingOnOneContactIsTheGrainsMass) {
  // With a single sphere-PD contact the grain reading's share is the whole: m* = m_s, what
  // effective_mass: sphere gives. A grain on one clamped particle rebounds with e under both (1%)
  // and the same velocity (1e-9), while the pair reading (m* = m_s m_p / (m_s + m_p)) comes back faster.
  auto shot = [](const std::string& contact) {
    const Scenario sim_sc =
        test::scenario(test::grains_yaml({fmt::format("position: [{0}, {0}, {1:.17g}], velocity: [0, 0, -1]",
                                                      test::kLoneParticle, test::kLoneParticle + 1.5e-3 + 1e-6)},
                                         "restitution: 0.5, friction: 0.3, " + contact, "end: 40 us",
                                         "  boundary: [{type: clamped, region: {type: all}}]"));
    Simulation sim(sim_sc);
    return run_to_rebound(sim);
  };
  const auto grain = shot("restitution_of: grain"), sphere = shot("effective_mass: sphere"), pair = shot("");
  std::printf("one clamped particle: e_n grain %.6f, effective_mass sphere %.6f, pair %.6f\n", grain.e_n, sphere.e_n,
              pair.e_n);
  EXPECT_NEAR(grain.e_n, 0.5, 0.005);
  EXPECT_NEAR(grain.e_n, sphere.e_n, 1e-9);
  EXPECT_GT(pair.e_n, 0.6);
}

// A gelcoat block 8 x 8 x 4 mm at 0.5 mm (2048 particles; no bond breaks at 1 m/s), clamped below
// z = `clamp_top`, and a 2 mm sand grain at 1 m/s onto the middle of its top face, 1.5 um above
// its first touch (the four particles around the middle, at once: a symmetric contact), with the
// restitution e read per pair or per grain.
std::string block_shot(double e, const std::string& reading, const std::string& clamp_top) {
  return fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}}
target:
  shape: {{type: box, min: [-4 mm, -4 mm, -4 mm], max: [4 mm, 4 mm, 0]}}
  spacing: 0.5 mm
  material: gelcoat
  boundary: [{{type: clamped, region: {{type: box, min: [-1, -1, -1], max: [1, 1, {}]}}}}]
impactors:
  - {{material: sand, diameter: 2 mm, position: [0, 0, 0.9505 mm], velocity: [0, 0, -1 m/s]}}
contact: {{restitution: {}, friction: 0.3, restitution_of: {}}}
time: {{end: 40 us, max_step: 1e-7 s}}
)",
                     clamp_top, e, reading);
}

// The grain's rebound on block_shot's block under both readings (the scenarios outlive their runs:
// a Simulation keeps a reference to its Scenario).
std::pair<ImpactorLog::Rebound, ImpactorLog::Rebound> grain_and_pair(double e, const std::string& clamp_top,
                                                                     const char* what) {
  const Scenario grain_sc = test::scenario(block_shot(e, "grain", clamp_top));
  Simulation grain(grain_sc);
  const auto g = run_to_rebound(grain);
  const Scenario pair_sc = test::scenario(block_shot(e, "pair", clamp_top));
  Simulation pair(pair_sc);
  const auto p = run_to_rebound(pair);
  std::printf("%s, e = %.1f: grain reading e_n %.4f, pair reading %.4f\n", what, e, g.e_n, p.e_n);
  return {g, p};
}

TEST(Restitution, GrainReadingGivesTheInputRestitutionOnAClampedBlock) {
  // The grain reading's dashpot, from the stiffness of the grain's whole contact (4 to 9 particles
  // here) and its own mass: on a block held still (every particle clamped) the grain's e_n is the
  // input (1%: the inclined pairs' tangential forces take a little more; with friction 0 it is
  // 0.499 / 0.800); the pair reading, with the light particles' m*, comes back much faster.
  for (const double e : {0.5, 0.8}) {
    const auto [g, p] = grain_and_pair(e, "1", "clamped block");
    ASSERT_EQ(g.status, "rebounded");
    EXPECT_NEAR(g.e_n / e, 1.0, 0.01);
    EXPECT_NEAR(g.normal.z, 1.0, 1e-9);
    EXPECT_GT(p.e_n, e + 0.1);
  }
}

TEST(Restitution, GrainReadingGivesTheInputRestitutionOnAnElasticBlock) {
  // The same block free but for its bottom 0.5 mm: the particles under the grain give way (the
  // grain's penetration below the undeformed surface is 20% more than its overlaps with them). The
  // dashpot acts on the grain's approach to the body and takes the whole contact's stiffness, its
  // reaction on the body as a whole: e_n is the input (1%; measured 0.498 / 0.797). Damping each
  // pair's overlap rate instead gave 0.603 / 0.846, and this dashpot with its reaction on the
  // touched particles 0.547 / 0.821 (their give stores part of its work and returns it). The
  // elastic block itself loses little: with e = 1 the grain comes back at 0.995.
  for (const double e : {0.5, 0.8}) {
    const auto [g, p] = grain_and_pair(e, "-3.5 mm", "elastic block");
    ASSERT_EQ(g.status, "rebounded");
    EXPECT_NEAR(g.e_n / e, 1.0, 0.01);
    EXPECT_GT(p.e_n, e + 0.1);
  }
}

TEST(Restitution, GrainReadingConservesMomentumAndBalancesEnergy) {
  // A free block (no clamp) struck by the grain, e = 0.5: the dashpot's reaction acts on the body,
  // so the total momentum of grain and block stays m_s v0 (1e-9 of it), and the energy balance
  // (kinetic + bond + contact springs + dissipated, the dissipated being the work of all contact
  // forces on the relative motion, the dashpot's on v_s - v_B) closes within 0.5% of the initial
  // kinetic energy while 3/4 of it is lost (measured 0.22% at a step of 1e-8 s, 0.66% at 3e-8 s:
  // the time discretisation's; the pair reading's, 0.31% and 0.92%, is no smaller).
  std::string yaml = block_shot(0.5, "grain", "-5 mm");  // the clamp region holds no particle
  yaml.replace(yaml.find("1e-7 s"), 6, "1e-8 s");
  const Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  auto momentum = [&] {
    const auto& sp = sim.system().spheres[0];
    const PdBody& b = sim.system().body;
    Vec3 p = sp.mass * sp.v;
    for (size_t i = 0; i < b.n; ++i) p += b.mass[i] * Vec3{b.v[0][i], b.v[1][i], b.v[2][i]};
    return p;
  };
  const Vec3 p0 = momentum();
  const double E0 = sim.energies().total();
  double worst_e = 0, worst_p = 0;
  while (sim.system().time < 30e-6) {
    sim.step(30e-6);
    if (sim.system().step % 10) continue;
    worst_e = std::max(worst_e, std::abs(sim.energies().total() - E0));
    worst_p = std::max(worst_p, norm(momentum() - p0));
  }
  // the grain's restitution relative to the block, whose centre of mass now moves: 0.485 (5%; the
  // free block keeps some of the energy as vibration)
  const auto& sp = sim.system().spheres[0];
  double block_mass = 0;
  for (const double m : sim.system().body.mass) block_mass += m;
  const double e_rel = (sp.v.z - (momentum().z - sp.mass * sp.v.z) / block_mass) / -p0.z * sp.mass;
  EXPECT_EQ(sim.sphere_contact().sphere_states()[0].pd_contacts, 0);
  EXPECT_NEAR(e_rel / 0.5, 1.0, 0.05);
  const double lost = sim.energies().dissipated;
  std::printf(
      "free block, grain reading: e_n relative to the block %.4f, worst |E - E0| / E0 = %.3g, |p - p0| / p0 = "
      "%.3g, dissipated %.3g of %.3g J\n",
      e_rel, worst_e / E0, worst_p / norm(p0), lost, E0);
  EXPECT_GT(lost, 0.5 * E0);
  EXPECT_LT(worst_e / E0, 5e-3);
  EXPECT_LT(worst_p / norm(p0), 1e-9);
}

}  // namespace
}  // namespace pdlee
