// A DEM sphere on a PD body (section 3.1 of the seed paper; validation.md section A1).
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"
#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/geometry/shapes.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

namespace {

std::string section31(const std::string& radius_rule, bool clamp) {
  // R = 0.05 m sphere at 0.01 m/s onto the centre of a 0.45 x 0.45 x 0.24 m PD block of PD particle
  // radius 0.015 m (Table 1: E = 1e8 Pa, nu = 0.25, rho = 1100 for both); no fracture.
  return fmt::format(
      R"(materials:
  soft: {{density: 1100, youngs_modulus: 1e8, poisson_ratio: 0.25}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [0.45, 0.45, 0.24]}}  # 15 x 15 x 8 particles (0.225 m is 7.5 diameters)
  spacing: 0.03
  material: soft
{}
impactors:
  - {{material: soft, diameter: 0.1, position: [0.225, 0.225, 0.29001], velocity: [0, 0, -0.01]}}
contact: {{restitution: 1, friction: 0.3, effective_radius: {}}}
pd: {{compression: elastic}}
time: {{end: 30 ms}}
)",
      clamp ? "  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 0.03]}}]" : "",
      radius_rule);
}

// Peak force and contact time from a force history sampled once per step.
struct ContactTrace {
  double peak = 0, t_in = -1, t_out = -1;
  void add(double force, double t) {
    peak = std::max(peak, force);
    if (force > 0 && t_in < 0) t_in = t;
    if (t_in > 0 && force == 0 && t_out < 0) t_out = t;
  }
  [[nodiscard]] double duration() const { return t_out - t_in; }
};

struct Result {
  double impulse = 0, peak = 0, duration = 0, rebound = 0;
};

Result run(Simulation& sim) {
  const Sphere& s = sim.system().spheres[0];
  const double m = s.mass, v0 = s.v.z;
  ContactTrace trace;
  while (sim.system().time < sim.scenario().time.end) {
    sim.step();
    trace.add(s.force.z, sim.system().time);
  }
  Result r;
  r.impulse = m * (s.v.z - v0);
  r.peak = trace.peak;
  r.duration = trace.duration();
  r.rebound = s.v.z;
  return r;
}

// Where a grain flying freely at v0 first touched the body, from the first step with contact: of
// the particles it overlaps, the one it met earliest (overlap / closing speed back in time), or the
// mean over exact ties (symmetric places).
Vec3 first_touch(const PdBody& b, const Sphere& s, const Vec3& v0) {
  std::vector<std::pair<double, Vec3>> met;
  double earliest = 0;
  for (size_t i = 0; i < b.n; ++i) {
    const Vec3 d = b.position(i) - s.x;
    const double overlap = s.radius + 0.5 * b.spacing - norm(d);
    if (overlap <= 0) continue;
    const double back = overlap / dot(v0, normalized(d));  // how long ago it touched this particle
    met.emplace_back(back, s.x + s.radius * normalized(d));
    earliest = std::max(earliest, back);
  }
  Vec3 sum{0, 0, 0};
  int count = 0;
  for (const auto& [back, p] : met)
    if (back >= earliest - 1e-6 * b.spacing / norm(v0)) {
      sum += p;
      ++count;
    }
  return (1.0 / count) * sum;
}

}  // namespace

TEST(Hybrid, Section31SphereOnPdHalfSpace) {
  for (const auto& rule : {"pair", "sphere"}) {
    Scenario sc = test::scenario(section31(rule, true));
    Simulation sim(sc);
    const double m = sim.system().spheres[0].mass;
    EXPECT_NEAR(m, 0.57596, 1e-4);
    const Result r = run(sim);
    // impulse (1 + e) m v, e = 1
    EXPECT_NEAR(r.impulse / (2 * m * 0.01), 1.0, 0.01) << rule;
    // pair R*: 1.85 N / 11.4 ms; R* = R_s: 2.48 N / 8.54 ms (validation.md A1), within 10%
    const double F = std::string(rule) == "pair" ? 1.852 : 2.483, T = std::string(rule) == "pair" ? 11.44e-3 : 8.535e-3;
    std::printf("%s: impulse/(2mv) = %.4f, peak %.3f N (%.3f), contact %.2f ms (%.2f)\n", rule,
                r.impulse / (2 * m * 0.01), r.peak, F, r.duration * 1e3, T * 1e3);
    EXPECT_NEAR(r.peak / F, 1.0, 0.10) << rule;
    EXPECT_NEAR(r.duration / T, 1.0, 0.10) << rule;
  }
}

TEST(Hybrid, MomentumIsConservedExactly) {
  // Free block (no clamp), oblique shot with friction: the sphere's impulse is minus the sum of the
  // PD particles' contact impulses (1e-12), and the total momentum is conserved (1e-10), under
  // both readings of N_k (Eq. 10-11).
  for (const char* averaging : {"spheres_per_particle", "particles_per_sphere"}) {
    std::string yaml = section31("pair", false);
    yaml.replace(yaml.find("velocity: [0, 0, -0.01]"), 23, "velocity: [0.004, 0.002, -0.01]");
    yaml.replace(yaml.find("contact: {"), 10, fmt::format("contact: {{averaging: {}, ", averaging));
    Scenario sc = test::scenario(yaml);
    Simulation sim(sc);
    const PdBody& b = sim.body();
    const Sphere& s = sim.system().spheres[0];
    const Vec3 p0 = s.mass * s.v;
    double worst = 0;
    // impulses with velocity Verlet's weights: each force call acts for half a step on each side
    auto pd_force = [&] {
      Vec3 f;
      for (const auto& [i, fi] : sim.sphere_contact().particle_forces()) f += fi;
      return f;
    };
    const double dt = sim.time_step().dt;
    Vec3 Js = 0.5 * dt * s.force, Jp = 0.5 * dt * pd_force();
    double peak = 0;
    for (int k = 0; k < 600; ++k) {
      sim.step();
      Js += dt * s.force;
      Jp += dt * pd_force();
      peak = std::max(peak, norm(s.force));
      Vec3 p = s.mass * s.v;
      for (size_t i = 0; i < b.n; ++i) p += b.mass[i] * Vec3{b.v[0][i], b.v[1][i], b.v[2][i]};
      worst = std::max(worst, norm(p - p0));
    }
    Js -= 0.5 * dt * s.force;  // the last force has acted for half a step only
    Jp -= 0.5 * dt * pd_force();
    ASSERT_GT(norm(Js), 0.5 * norm(p0)) << averaging;  // the sphere did rebound
    EXPECT_LT(norm(Js + Jp) / norm(Js), 1e-12) << averaging;
    EXPECT_LT(norm(s.mass * s.v - p0 - Js) / norm(Js), 1e-10) << averaging;
    EXPECT_LT(worst / norm(p0), 1e-10) << averaging;
    std::printf("%s: peak force %.4g N\n", averaging, peak);
  }
}

TEST(Hybrid, TwoGrainsCollideHeadOnAsHertzPredicts) {
  // Two spheres head-on through the solver (the PD target is one particle far away), against
  // closed-form Hertz with R* = R1 R2/(R1 + R2), m* = m1 m2/(m1 + m2), e = 1; >= 400 steps per contact.
  struct Case {
    double d1, d2, v1, v2;
    const char *m1, *m2;
  };
  const Case cases[] = {{2e-3, 2e-3, 5, -5, "sand", "sand"},
                        {1e-3, 3e-3, 30, -2, "sand", "sand"},
                        {2e-3, 4e-3, 1, -0.5, "sand", "gelcoat"},
                        {0.1, 0.1, 0.01, -0.01, "soft", "soft"}};  // section 3.1's sphere and material
  for (const auto& c : cases) {
    auto yaml = fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33}}
  soft: {{density: 1100, youngs_modulus: 1e8, poisson_ratio: 0.25}}
target:
  shape: {{type: box, min: [10, 10, 10], max: [10.001, 10.001, 10.001]}}
  spacing: 1 mm
  material: sand
impactors:
  - {{material: {}, diameter: {}, position: [{:.17g}, 0, 0], velocity: [{}, 0, 0]}}
  - {{material: {}, diameter: {}, position: [{:.17g}, 0, 0], velocity: [{}, 0, 0]}}
contact: {{restitution: 1, friction: 0.3}}
time: {{end: 1, step: 1e-9 s}}
)",
                            c.m1, c.d1, -0.5 * c.d1 - 1e-9, c.v1, c.m2, c.d2, 0.5 * c.d2 + 1e-9, c.v2);
    Scenario sc = test::scenario(yaml);
    Simulation sim(sc);
    const auto& sp = sim.system().spheres;
    const auto &a = sc.materials[sc.material_index(c.m1)], &b2 = sc.materials[sc.material_index(c.m2)];
    HertzNormal law;
    law.Estar = HertzNormal::effective_modulus(a.youngs_modulus, a.poisson_ratio, b2.youngs_modulus, b2.poisson_ratio);
    law.Rstar = sp[0].radius * sp[1].radius / (sp[0].radius + sp[1].radius);
    law.mstar = sp[0].mass * sp[1].mass / (sp[0].mass + sp[1].mass);
    const double vrel = c.v1 - c.v2;
    const double dmax = law.max_overlap(vrel), fmax = law.elastic(dmax), tc = law.contact_time(vrel);
    sim.set_dt(tc / 500);
    ContactTrace trace;
    double overlap = 0;
    const double p0 = sp[0].mass * sp[0].v.x + sp[1].mass * sp[1].v.x;
    while (trace.t_out < 0 && sim.system().time < 3 * tc) {
      sim.step();
      trace.add(norm(sp[0].force), sim.system().time);
      overlap = std::max(overlap, sp[0].radius + sp[1].radius - norm(sp[1].x - sp[0].x));
    }
    const std::string what =
        fmt::format("{} mm {} at {} m/s on {} mm {} at {} m/s", c.d1 * 1e3, c.m1, c.v1, c.d2 * 1e3, c.m2, c.v2);
    std::printf("%s: peak %.5g N (Hertz %.5g), overlap %.5g m (%.5g), contact %.5g s (%.5g)\n", what.c_str(),
                trace.peak, fmax, overlap, dmax, trace.duration(), tc);
    EXPECT_NEAR(trace.peak / fmax, 1.0, 0.01) << what;
    EXPECT_NEAR(overlap / dmax, 1.0, 0.01) << what;
    EXPECT_NEAR(trace.duration() / tc, 1.0, 0.01) << what;
    EXPECT_NEAR((sp[0].v.x - sp[1].v.x) / -vrel, 1.0, 1e-3) << what;  // elastic: the relative velocity reverses
    EXPECT_NEAR(sp[0].mass * sp[0].v.x + sp[1].mass * sp[1].v.x, p0, 1e-12 * sp[0].mass * std::abs(vrel));
  }
}

TEST(Hybrid, GrainOnAGelcoatWallInTheSolver) {
  // validation.md A2: 2 mm sand on a gelcoat wall at 70 m/s, e = 1: 494 N, 137.7 um, 5.79 us (1%),
  // here through the solver's sphere integration (>= 200 steps per contact).
  const std::string yaml = test::grain_on_wall_yaml("position: [0, 0, 1.001 mm], velocity: [0, 0, -70 m/s]",
                                                    "restitution: 1, friction: 0.3", "end: 8 us, step: 5e-9 s");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  ContactTrace trace;
  double overlap = 0;
  while (sim.system().time < 8e-6) {
    sim.step();
    trace.add(s.force.z, sim.system().time);
    overlap = std::max(overlap, 1e-3 - s.x.z);
  }
  EXPECT_NEAR(trace.peak / 494, 1.0, 0.01);
  EXPECT_NEAR(overlap / 137.7e-6, 1.0, 0.01);
  EXPECT_NEAR(trace.duration() / 5.79e-6, 1.0, 0.01);
  EXPECT_NEAR(s.v.z / 70, 1.0, 1e-3);
}

TEST(Hybrid, EnergyBalanceWithDampingAndFriction) {
  // section 3.1 set-up, oblique (v_t = v_n), e = 0.5, friction 0.3: the sphere's lost kinetic energy
  // = target kinetic + bond + contact springs + damping and friction losses (within 2%)
  std::string yaml = section31("pair", true);
  yaml.replace(yaml.find("velocity: [0, 0, -0.01]"), 23, "velocity: [0.01, 0, -0.01]");
  yaml.replace(yaml.find("restitution: 1"), 14, "restitution: 0.5");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const double E0 = sim.energies().total();
  double worst = 0;
  while (sim.system().time < sc.time.end) {
    sim.step();
    worst = std::max(worst, std::abs(sim.energies().total() - E0));
  }
  const Energies e = sim.energies();
  EXPECT_GT(e.dissipated, 0.05 * E0);  // the losses are substantial, so the check means something
  std::printf("energy balance: worst |E - E0| / E0 = %.3g, dissipated %.3g of %.3g J\n", worst / E0, e.dissipated, E0);
  EXPECT_LT(worst / E0, 0.02);
}

TEST(Hybrid, AimedGrainsFirstTouchTheAimPoint) {
  // Normal and oblique shots at the apex and off it, across and along the blade, on a 1 mm shell:
  // the flight direction makes the asked angle with the surface (0.1 deg) and the first contact
  // (the contact point with the particle touched first) lies within dx/2 of the aim point.
  // The line of flight is aimed at the particles' envelope (dem/aim.cpp); aimed at the analytic
  // surface instead, the 30 deg shot missed by 0.56 dx. The grazing 20 deg shot is the exception: on
  // the staircase the lattice makes of the curved surface a 2-spacing grain at 20 deg can only touch
  // protruding corners, and the best line over a fine search misses by 0.59 dx (a geometric limit,
  // checked against 0.75 dx so that it does not get worse). The first contact also equals the one
  // pdlee predicts (summary.json `predicted_first_contact`) to 1e-3 dx.
  struct Shot {
    double angle_deg, offset_mm;
    const char* line;
  };
  const Shot shots[] = {{90, 0, "across"}, {45, 0, "across"},   {30, 5, "across"}, {60, -8, "across"},
                        {45, 6, "along"},  {20, 3.3, "across"}, {90, 7, "across"}, {30, -4, "along"}};
  for (const auto& sh : shots) {
    auto yaml = fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33}}
target:
  shape: {{type: leading_edge, apex_radius: 11.8 mm, thickness: 4 mm}}
  spacing: 1 mm
  material: gelcoat
impactors:
  - {{material: sand, diameter: 2 mm, aim: {{speed: 70 m/s, angle: {} deg, offset: {} mm, line: {}, gap: 20 um}}}}
pd: {{compression: elastic}}
time: {{end: 20 us, max_step: 1e-8 s}}
)",
                            sh.angle_deg, sh.offset_mm, sh.line);
    Scenario sc = test::scenario(yaml);
    const auto& im = sc.impactors[0];
    const double a = std::asin(-dot(normalized(im.velocity), im.aim_normal)) * 180 / std::numbers::pi;
    EXPECT_NEAR(a, sh.angle_deg, 0.1) << sh.line << " " << sh.offset_mm;
    Simulation sim(sc);
    const PdBody& b = sim.body();
    const Sphere& s = sim.system().spheres[0];
    Vec3 first{1e9, 1e9, 1e9};
    for (int k = 0; k < 2000 && first.x > 1e8; ++k) {
      sim.step();
      if (norm(s.force) == 0) continue;
      // where the grain first touches: of the particles it overlaps in the first step with contact,
      // the one it met earliest (overlap / closing speed back in time), or the mean over exact ties
      // (symmetric places). The grain flew freely until this step, at its initial velocity.
      first = first_touch(b, s, im.velocity);
    }
    ASSERT_LT(first.x, 1e8) << "no contact";
    std::printf(
        "aim %s %.0f deg %+.1f mm: first contact %.3f dx from the aim point (predicted %.3f dx, %.3f dx from the "
        "prediction)\n",
        sh.line, sh.angle_deg, sh.offset_mm, norm(first - im.aim_point) / b.spacing,
        norm(sim.aim_contact_points()[0] - im.aim_point) / b.spacing,
        norm(first - sim.aim_contact_points()[0]) / b.spacing);
    EXPECT_LT(norm(first - sim.aim_contact_points()[0]), 1e-3 * b.spacing)
        << sh.line << " " << sh.angle_deg << " " << sh.offset_mm;
    const double allowed = sh.angle_deg < 25 ? 0.75 : 0.5;
    EXPECT_LT(norm(first - im.aim_point), allowed * b.spacing) << sh.line << " " << sh.angle_deg << " " << sh.offset_mm;
  }
}

TEST(Hybrid, AimedAtAnyFaceTouchesOnTimeAtThePoint) {
  // impactors[].aim with aim.point on a flat box face and on a sphere (dem/aim.cpp, aim_start and
  // aim_at): normal and oblique shots, the default in-plane direction and given ones off the axes,
  // faces other than +z, points above a particle and between particles, a launch time. The flight
  // makes the asked angle with the face (1e-9) and its tangential part points along the given
  // direction projected onto the face (1e-9); the first step with contact is the one in which
  // gap / (v sin(angle)) + launch_time falls, to within one step; and the first contact (found as
  // in AimedGrainsFirstTouchTheAimPoint) is the predicted one to 1e-3 dx and near the aim point. On
  // the flat face the particles' envelope (spheres of dx/2 whose tops touch the face) holds no point
  // nearer than (sqrt(3) - 1)/2 dx = 0.366 dx to a point between four of them, so that is the bound
  // there (measured: 0.001 dx above a particle, 0.02 dx at the tie between four, 0.20-0.28 dx
  // elsewhere); on the sphere's staircase 0.5 dx, as on the leading edge (measured 0.36 dx).
  struct Shot {
    const char* where;  // the point, a YAML list
    double angle_deg;
    Vec3 direction;      // aim.direction; zero: left to the default
    const char* normal;  // aim.normal, or ""
    double launch_us;
    bool sphere;  // on a sphere of radius 4.4 mm instead of the 8 x 8 x 4 mm box
  };
  const Vec3 dflt{0, 0, 0};
  const Shot shots[] = {
      {"[4.25 mm, 4.25 mm, 4 mm]", 90, dflt, "", 0, false},        // normal, above a particle
      {"[4 mm, 4 mm, 4 mm]", 90, dflt, "", 0, false},              // normal, between four particles
      {"[4.25 mm, 4.25 mm, 4 mm]", 45, dflt, "", 0, false},        // 45 deg along +x (the default)
      {"[3.1 mm, 4.7 mm, 4 mm]", 45, {1, 2, 0}, "", 0, false},     // off the lattice, off the axes
      {"[3.6 mm, 4.1 mm, 4 mm]", 30, {-1, 1, 0.5}, "", 0, false},  // projected onto the face
      {"[8 mm, 4.3 mm, 2.2 mm]", 45, dflt, "", 0, false},          // the +x face: along +y
      {"[3.3 mm, 0, 2.9 mm]", 60, {1, 0, 1}, "", 0.2, false},      // the -y face, a launch time
      {"[5.5 mm, 4 mm, 4 mm]", 45, dflt, "[0, 0, 1]", 0, false},   // the normal given
      {"[2.2 mm, 0, 3.8105118 mm]", 45, {0, 1, 0}, "", 0, true},   // a sphere, 30 deg off its top
      {"[4.25 mm, 4.25 mm, 4.004 mm]", 45, dflt, "", 0, false},    // 0.8% dx off the face: moved onto it
  };
  for (const auto& sh : shots) {
    const std::string shape = sh.sphere ? "{type: sphere, center: [0, 0, 0], radius: 4.4 mm}"
                                        : "{type: box, min: [0, 0, 0], max: [8 mm, 8 mm, 4 mm]}";
    std::string extra;
    if (norm(sh.direction) > 0)
      extra += fmt::format("direction: [{}, {}, {}], ", sh.direction.x, sh.direction.y, sh.direction.z);
    if (*sh.normal) extra += fmt::format("normal: {}, ", sh.normal);
    if (sh.launch_us > 0) extra += fmt::format("launch_time: {} us, ", sh.launch_us);
    auto yaml = fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33}}
target:
  shape: {}
  spacing: 0.5 mm
  material: gelcoat
impactors:
  - {{material: sand, diameter: 2 mm, aim: {{point: {}, speed: 70 m/s, angle: {} deg, {}gap: 20 um}}}}
pd: {{compression: elastic}}
time: {{end: 2 us, max_step: 1e-8 s}}
)",
                            shape, sh.where, sh.angle_deg, extra);
    Scenario sc = test::scenario(yaml);
    const auto& im = sc.impactors[0];
    const std::string what =
        fmt::format("{} {} at {} deg {}", sh.sphere ? "sphere" : "box", sh.where, sh.angle_deg, extra);
    if (!sh.sphere) {  // the aim point lies on the face (moved onto it from within 1% dx)
      const auto faces = surface_faces_at(sc.target.shape, im.aim_point, 0.0);
      ASSERT_EQ(faces.size(), 1u) << what;
      EXPECT_EQ(norm(faces[0].point - im.aim_point), 0.0) << what;
      EXPECT_EQ(norm(faces[0].normal - im.aim_normal), 0.0) << what;
    }
    const Vec3 v = normalized(im.velocity), n = im.aim_normal;
    const double theta = sh.angle_deg * std::numbers::pi / 180;
    EXPECT_NEAR(-dot(v, n), std::sin(theta), 1e-9) << what;
    EXPECT_NEAR(norm(im.velocity), 70.0, 1e-9) << what;
    if (sh.angle_deg < 90) {
      // the asked direction projected onto the face: given, else +x (+y on a face normal to x)
      Vec3 dir = norm(sh.direction) > 0 ? sh.direction : (std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
      dir = normalized(dir - dot(dir, n) * n);
      const Vec3 tangential = v - dot(v, n) * n;
      EXPECT_NEAR(norm(normalized(tangential) - dir), 0.0, 1e-9) << what;
    }
    const double launch = 1e-6 * sh.launch_us;
    const double predicted = 20e-6 / (70 * std::sin(theta)) + launch;
    Simulation sim(sc);
    const PdBody& b = sim.body();
    const Sphere& s = sim.system().spheres[0];
    Vec3 first{1e9, 1e9, 1e9};
    double t_before = 0, t_touch = -1, dt = 0;
    for (int k = 0; k < 2000 && first.x > 1e8; ++k) {
      t_before = sim.system().time;
      sim.step();
      dt = sim.system().time - t_before;
      if (norm(s.force) == 0) continue;
      t_touch = sim.system().time;
      first = first_touch(b, s, im.velocity);
    }
    ASSERT_GT(t_touch, 0) << "no contact: " << what;
    std::printf(
        "aim %s: first contact at %.4f us (predicted %.4f us, step %.3g us), %.3f dx from the aim point, "
        "%.2g dx from the prediction\n",
        what.c_str(), t_touch * 1e6, predicted * 1e6, dt * 1e6, norm(first - im.aim_point) / b.spacing,
        norm(first - sim.aim_contact_points()[0]) / b.spacing);
    // contact is seen at the end of the step in which it began
    EXPECT_GT(predicted, t_touch - dt - 1e-15) << what;
    EXPECT_LE(predicted, t_touch + 1e-15) << what;
    EXPECT_LT(norm(first - sim.aim_contact_points()[0]), 1e-3 * b.spacing) << what;
    EXPECT_LT(norm(first - im.aim_point), (sh.sphere ? 0.5 : 0.5 * (std::sqrt(3.0) - 1)) * b.spacing) << what;
  }
}

TEST(Hybrid, ContactAwareStepKeepsTheImpactAndSkipsTheFlight) {
  // A 2 mm grain flies 0.35 mm to a gelcoat block at 70 m/s. Paper mode: 1e-8 s throughout.
  // contact_aware: the free flight at safety x stable, the contact at 1e-8 s; peak force, contact
  // duration and rebound velocity agree within 1%, with fewer steps.
  auto run = [](const char* mode) {
    auto yaml = fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33}}
target:
  shape: {{type: box, min: [-4 mm, -4 mm, -4 mm], max: [4 mm, 4 mm, 0]}}
  spacing: 0.5 mm
  material: gelcoat
  boundary: [{{type: clamped, region: {{type: box, min: [-1, -1, -1], max: [1, 1, -3.5 mm]}}}}]
impactors:
  - {{material: sand, diameter: 2 mm, position: [0.1 mm, 0.2 mm, 1.35 mm], velocity: [0, 0, -70 m/s]}}
contact: {{restitution: 0.5}}
pd: {{compression: elastic}}
time: {{end: 16 us, max_step: 1e-8 s, adaptive: {}}}
)",
                            mode);
    Scenario sc = test::scenario(yaml);
    Simulation sim(sc);
    const Sphere& s = sim.system().spheres[0];
    struct R {
      double peak = 0, t_contact = 0, vz = 0, dt_free = 0, dt_contact = 1;
      long steps = 0;
    } r;
    while (sim.system().time < sc.time.end) {
      sim.step(sc.time.end);
      const double dt = sim.time_step().dt;
      if (norm(s.force) > 0) {
        r.t_contact += dt;
        r.dt_contact = std::min(r.dt_contact, dt);
        r.peak = std::max(r.peak, norm(s.force));
      } else if (sim.system().time < 4e-6) {
        r.dt_free = std::max(r.dt_free, dt);
      }
      ++r.steps;
    }
    EXPECT_NEAR(sim.system().time, sc.time.end, 1e-15);
    r.vz = s.v.z;
    return r;
  };
  const auto paper = run("paper"), aware = run("contact_aware");
  std::printf(
      "paper: %ld steps, peak %.4g N, contact %.4g s, vz %.4g; contact_aware: %ld steps (free flight dt %.3g s), peak "
      "%.4g N, contact %.4g s, vz %.4g\n",
      paper.steps, paper.peak, paper.t_contact, paper.vz, aware.steps, aware.dt_free, aware.peak, aware.t_contact,
      aware.vz);
  EXPECT_NEAR(paper.dt_free, 1e-8, 1e-20);
  EXPECT_GT(aware.dt_free, 2e-8);                   // the flight ran at the PD step
  EXPECT_LE(aware.dt_contact, 1e-8 * (1 + 1e-12));  // the contact at the cap
  EXPECT_LT(aware.steps, 0.8 * paper.steps);
  EXPECT_NEAR(aware.peak / paper.peak, 1.0, 0.01);
  EXPECT_NEAR(aware.t_contact / paper.t_contact, 1.0, 0.01);
  EXPECT_NEAR(aware.vz / paper.vz, 1.0, 0.01);
}

TEST(Hybrid, SandGrainOnTheLeadingEdgeBalancesEnergy) {
  // Section 5.1 at 1 mm (a smaller piece of the layered section): a 2 mm grain at 70 m/s, normal to
  // the apex, e = 0.5, friction 0.3. It breaks gelcoat bonds and rebounds, and the energy balance
  // closes within 2% of the grain's lost kinetic energy: lost = target kinetic + bond + released by
  // broken bonds + damping and friction losses + contact energy.
  std::string materials = test::kLaminateMaterials;
  materials.replace(materials.find("materials:\n"), 11,
                    "materials:\n  sand: {density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}\n");
  const std::string yaml = materials + R"(
target:
  shape: {type: leading_edge, apex_radius: 11.8 mm, apex_height: 20 mm, half_width: 8 mm, y_min: 8 mm, length: 12 mm}
  spacing: 1 mm
  layers:
    - {name: gelcoat, material: gelcoat, thickness: 2 mm}
    - {name: csm, material: csm, thickness: 2 mm}
    - {name: glass_epoxy, material: glass_epoxy, thickness: 4 mm}
  boundary:
    - {type: clamped, region: {type: box, min: [-20 mm, 0, -1 mm], max: [20 mm, 11 mm, 13 mm]}}
impactors:
  - {material: sand, diameter: 2 mm, aim: {speed: 70 m/s, angle: 90 deg, gap: 20 um}}
contact: {restitution: 0.5, friction: 0.3}
time: {end: 11 us, max_step: 1e-8 s, adaptive: contact_aware}
)";
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  const double ke0 = 0.5 * s.mass * dot(s.v, s.v), E0 = sim.energies().total();
  bool touched = false;
  while (sim.system().time < sc.time.end) {
    sim.step(sc.time.end);
    touched = touched || norm(s.force) > 0;
  }
  const Energies e = sim.energies();
  const double grain = 0.5 * s.mass * dot(s.v, s.v) + 0.5 * s.inertia * dot(s.omega, s.omega);
  const double lost = ke0 - grain, target = e.kinetic - grain;
  const double booked = target + e.bond + e.released + e.dissipated + e.contact;
  std::printf(
      "grain lost %.4g J: target kinetic %.4g, bond %.4g, released %.4g, contact losses %.4g, contact energy %.3g; "
      "balance %.3g; %llu broken bonds; rebound %.4g m/s\n",
      lost, target, e.bond, e.released, e.dissipated, e.contact, (booked - lost) / lost,
      static_cast<unsigned long long>(sim.broken_this_run()), s.v.y);
  ASSERT_TRUE(touched);
  EXPECT_GT(s.v.y, 10.0);                        // rebounded
  EXPECT_EQ(sim.sphere_contact().active(), 0u);  // and left
  EXPECT_GT(sim.broken_this_run(), 50u);         // gelcoat bonds broke
  EXPECT_GT(e.released, 0.02 * lost);            // and their energy is a real part of the balance
  EXPECT_NEAR(booked / lost, 1.0, 0.02);
  EXPECT_NEAR(e.total() / E0, 1.0, 0.02 * lost / E0);
}

namespace {

// A 2 mm sand grain touching the lone gelcoat particle of test::grains_yaml (1 mm): E* and the pair
// R* = R_s r_p / (R_s + r_p) written out.
const double kSandGelcoatEstar = 1.0 / ((1 - 0.2 * 0.2) / 90e9 + (1 - 0.33 * 0.33) / 7e9);
const double kPairRstar = 1e-3 * 0.5e-3 / (1e-3 + 0.5e-3);

// A grain's flow map (test::grains_yaml) placing it on the line through the lone particle along
// direction d (unit), `gap` outside touching range, moving at velocity v.
std::string grain_toward_particle(Vec3 d, double gap, Vec3 v) {
  const double c = test::kLoneParticle, reach = 1e-3 + 0.5e-3 + gap;
  return fmt::format("position: [{:.17g}, {:.17g}, {:.17g}], velocity: [{:.17g}, {:.17g}, {:.17g}]", c + reach * d.x,
                     c + reach * d.y, c + reach * d.z, v.x, v.y, v.z);
}

}  // namespace

TEST(Hybrid, GrainOnAFreeParticleReboundsWithTheInputRestitution) {
  // A 2 mm grain hits one free, unbonded gelcoat particle head-on at 5 m/s (cell mass 1.4e-6 kg against
  // the grain's 1.11e-5 kg, no friction): a two-body impact, whose relative velocity reverses with the
  // input e (1%) because the damping of Eq. 10 uses the pair's m* = m_s m_p / (m_s + m_p)
  // (contact.effective_mass: pair). Momentum is conserved (1e-12), the energy dissipated is what the
  // relative motion loses, 1/2 m* v^2 (1 - e^2) (1%), and with e = 1 nothing is dissipated at any step
  // (the contact's stored Hertz energy is the work of its force): within 3e-3 of 1/2 m* v^2, since the
  // booked work of the pair forces (their power at the half-step velocities, trapezoid in time) is
  // first order in dt: 5.5e-3 at 1000 steps per contact, 1.1e-3 at the 5000 here.
  for (const double e : {1.0, 0.5, 0.3}) {
    const std::string yaml =
        test::grains_yaml({grain_toward_particle({0, 0, 1}, 1e-6, {0, 0, -5})},
                          fmt::format("restitution: {}, friction: 0", e), "end: 20 us, step: 1e-9 s");
    Scenario sc = test::scenario(yaml);
    Simulation sim(sc);
    const Sphere& s = sim.system().spheres[0];
    const PdBody& b = sim.body();
    const double ms = s.mass, mp = b.mass[0], mstar = ms * mp / (ms + mp), k_rel = 0.5 * mstar * 25;
    double worst = 0;
    bool touched = false;
    while (sim.system().time < sc.time.end && !(touched && sim.sphere_contact().active() == 0)) {
      sim.step();
      touched = touched || sim.sphere_contact().active() > 0;
      worst = std::max(worst, std::abs(sim.sphere_contact().dissipated()));
    }
    ASSERT_TRUE(touched);
    ASSERT_EQ(sim.sphere_contact().active(), 0u) << "e = " << e << ": the contact ended";
    const double vrel = s.v.z - b.v[2][0];
    std::printf("e = %.1f: relative rebound %.5f, dissipated %.5g of %.5g J\n", e, vrel / 5,
                sim.sphere_contact().dissipated(), k_rel);
    EXPECT_NEAR(vrel / (5 * e), 1.0, 0.01) << "e = " << e;
    EXPECT_NEAR(ms * s.v.z + mp * b.v[2][0], ms * -5, 1e-12 * ms * 5) << "e = " << e;
    if (e == 1) {
      EXPECT_LT(worst, 1.5e-3 * k_rel);
    } else {
      EXPECT_NEAR(sim.sphere_contact().dissipated() / (k_rel * (1 - e * e)), 1.0, 0.01) << "e = " << e;
    }
  }
}

TEST(Hybrid, TwoGrainsOnOneParticleEachFeelHalfItsForce) {
  // Eq. 10-11's 1/N_k under reading A (spheres_per_particle, the default): two grains hit one free
  // particle head-on from opposite sides at once at 3 m/s (e = 1, no friction). The particle has N_k
  // = 2, so each pair force is halved; by symmetry the particle stays put and each grain rebounds as
  // from a fixed body of half the stiffness: closed-form Hertz (Johnson) with E*/2, the pair R* and
  // the grain's mass. Contact time and deepest overlap within 1%; the particle does not move (1e-6
  // of the overlap).
  const double v = 3;
  const std::vector<std::string> grains = {grain_toward_particle({0, 0, 1}, 1e-6, {0, 0, -v}),
                                           grain_toward_particle({0, 0, -1}, 1e-6, {0, 0, v})};
  const std::string yaml = test::grains_yaml(grains, "restitution: 1, friction: 0", "end: 20 us, step: 5e-9 s");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  const PdBody& b = sim.body();
  HertzNormal half;
  half.Estar = 0.5 * kSandGelcoatEstar;
  half.Rstar = kPairRstar;
  half.mstar = s.mass;
  ContactTrace trace;
  double overlap = 0, moved = 0;
  while (sim.system().time < sc.time.end && trace.t_out < 0) {
    sim.step();
    trace.add(norm(s.force), sim.system().time);
    overlap = std::max(overlap, 1.5e-3 - norm(s.x - b.position(0)));
    moved = std::max(moved, norm(b.position(0) - Vec3{1, 1, 1} * test::kLoneParticle));
  }
  ASSERT_GT(trace.t_out, 0);
  std::printf("two grains on one particle: contact %.5g s (Hertz with E*/2: %.5g), overlap %.5g m (%.5g)\n",
              trace.duration(), half.contact_time(v), overlap, half.max_overlap(v));
  EXPECT_NEAR(trace.duration() / half.contact_time(v), 1.0, 0.01);
  EXPECT_NEAR(overlap / half.max_overlap(v), 1.0, 0.01);
  EXPECT_LT(moved, 1e-6 * overlap);
}

TEST(Hybrid, GrainSlidingOverAClampedParticleFeelsTheCoulombLimit) {
  // Eq. 12 on the sphere-PD path: a grain slides over one clamped particle, v_n = 1 m/s, v_t = 3 m/s
  // (gross sliding: v_t / v_n > 7/2 mu (1 + e)), mu = 0.3, e = 0.5. The pair's tangential force never
  // exceeds mu times its normal force (1e-12) and reaches it (1e-9); the friction impulse is mu times
  // the normal impulse (1e-3: a step or two may stick where the contact begins or ends).
  const std::string grain = grain_toward_particle({0, 0, 1}, 1e-6, {3, 0, -1});
  Scenario sc = test::scenario(test::grains_yaml({grain}, "restitution: 0.5, friction: 0.3", "end: 20 us, step: 5e-9 s",
                                                 "  boundary: [{type: clamped, region: {type: all}}]"));
  Simulation sim(sc);
  const Sphere& s = sim.system().spheres[0];
  const PdBody& b = sim.body();
  double jn = 0, jt = 0, most = 0;
  bool touched = false;
  while (sim.system().time < sc.time.end && !(touched && sim.sphere_contact().active() == 0)) {
    sim.step();
    if (sim.sphere_contact().active() == 0) continue;
    touched = true;
    const Vec3 n = normalized(b.position(0) - s.x);  // from the grain to the particle
    const double fn = -dot(s.force, n);
    const double ft = norm(s.force + fn * n);
    jn += fn;
    jt += ft;
    most = std::max(most, ft / fn);
  }
  ASSERT_TRUE(touched);
  EXPECT_EQ(b.v[0][0], 0.0) << "clamped";
  std::printf("sliding over a clamped particle: max |F_t| / F_n %.12f, friction / normal impulse %.6f\n", most,
              jt / jn);
  EXPECT_LE(most, 0.3 * (1 + 1e-12));
  EXPECT_NEAR(most, 0.3, 0.3e-9);
  EXPECT_NEAR(jt / jn, 0.3, 0.3e-3);
}

TEST(Hybrid, AGrainStartingInsideTheTargetAGrainOrAWallIsRefused) {
  // A sphere touches a particle when their centres are closer than R + dx/2 (the contact's reach):
  // a start a quarter spacing inside that reach is refused, naming the grain and the overlap; a
  // start just outside it runs.
  const double dx = 1e-3, R = 1e-3;
  const Scenario plain = test::scenario(test::box_yaml(3, 3, 3, dx, "gelcoat"));
  const PdBody body = build_body(plain);
  size_t top = 0;
  for (size_t i = 0; i < body.n; ++i)
    if (body.X[2][i] > body.X[2][top]) top = i;
  auto grain_at = [&](double gap) {
    const std::string extra = fmt::format(
        "impactors:\n  - {{material: glass_epoxy, diameter: 2 mm, position: [{} m, {} m, {} m], velocity: [0, 0, "
        "-1 m/s]}}",
        body.X[0][top], body.X[1][top], body.X[2][top] + R + gap);
    return test::scenario(test::box_yaml(3, 3, 3, dx, "gelcoat", "", extra));
  };
  try {
    Simulation sim(grain_at(0.25 * dx));
    ADD_FAILURE() << "a grain a quarter spacing inside the contact reach was not refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "impactors[0].position");
    EXPECT_NE(e.message().find("impactor 0 starts overlapping the target"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("by 0.25 mm"), std::string::npos) << e.message();
  }
  EXPECT_NO_THROW(Simulation sim(grain_at(0.5 * dx + 1e-9)));

  // two grains 1 um into each other, far above the body; a wall 1 um into a grain
  const std::string pair = R"(impactors:
  - {material: glass_epoxy, diameter: 2 mm, position: [0, 0, 20 mm]}
  - {material: glass_epoxy, diameter: 2 mm, position: [1.999 mm, 0, 20 mm]})";
  EXPECT_THROW(Simulation(test::scenario(test::box_yaml(3, 3, 3, dx, "gelcoat", "", pair))), InputError);
  try {
    Simulation sim(test::scenario(test::grain_on_wall_yaml("position: [0, 0, 0.999 mm], velocity: [0, 0, -1 m/s]",
                                                           "restitution: 1", "end: 1 us")));
    ADD_FAILURE() << "a grain 1 um into the wall was not refused";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("overlapping wall 0 by 0.001 mm"), std::string::npos) << e.message();
  }
  EXPECT_NO_THROW(Simulation(test::scenario(test::grain_on_wall_yaml(
      "position: [0, 0, 1.001 mm], velocity: [0, 0, -1 m/s]", "restitution: 1", "end: 1 us"))));
}
