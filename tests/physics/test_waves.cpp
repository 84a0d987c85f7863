// Waves in bars with periodic lateral faces (validation.md section D) and energy conservation.
#include <gtest/gtest.h>

#include <numbers>
#include <set>

#include "helpers.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

namespace {

// Mean v_z of each lattice slab along z (lateral faces are periodic, so slabs move as one).
std::vector<double> slab_velocity(const PdBody& b) {
  std::vector<double> v(b.dims[2], 0.0);
  std::vector<int> cnt(b.dims[2], 0);
  for (size_t i = 0; i < b.n; ++i) {
    const int k = static_cast<int>(std::lround((b.X[2][i] - b.origin.z) / b.spacing));
    v[k] += b.v[2][i];
    ++cnt[k];
  }
  for (size_t k = 0; k < v.size(); ++k) v[k] /= cnt[k];
  return v;
}

// Energy-weighted centre of the pulse within [lo, hi] (m).
double pulse_centre(const PdBody& b, double lo, double hi) {
  auto v = slab_velocity(b);
  double m = 0, s = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    const double z = b.origin.z + k * b.spacing;
    if (z < lo || z > hi) continue;
    m += v[k] * v[k];
    s += v[k] * v[k] * z;
  }
  return s / m;
}

void run_until(Simulation& sim, double t) {
  while (sim.system().time + 0.5 * sim.time_step().dt < t) sim.step();
}

double measured_speed(const std::string& pd) {
  const double z0 = 0.08, w = 0.02;
  auto yaml = test::box_yaml(7, 7, 400, 1e-3, "glass_epoxy",
                             fmt::format(R"(  periodic: [x, y]
  initial_velocity:
    - {{type: pulse, region: {{type: all}}, center: [0, 0, {}], direction: [0, 0, 1], width: {}, amplitude: 0.1 m/s}})",
                                         z0, w),
                             pd + "\ntime: {end: 100 us}");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const double c_guess = 3500;
  const double t1 = 16e-6, t2 = 64e-6;
  run_until(sim, t1);
  const double tt1 = sim.system().time;
  const double z1 = pulse_centre(sim.body(), z0 + c_guess * tt1 - 3 * w, z0 + c_guess * tt1 + 3 * w);
  run_until(sim, t2);
  const double tt2 = sim.system().time;
  const double z2 = pulse_centre(sim.body(), z0 + c_guess * tt2 - 3 * w, z0 + c_guess * tt2 + 3 * w);
  const double c = (z2 - z1) / (tt2 - tt1);
  std::printf("P-wave speed %.1f m/s over %.1f mm (%s)\n", c, (z2 - z1) * 1e3, pd.c_str());
  return c;
}

}  // namespace

TEST(Waves, LongPulseTravelsAtTheLatticePWaveSpeed) {
  // glass/epoxy: 3603 m/s without partial volumes, 3260 m/s with LAMMPS's factor (+-1%)
  EXPECT_NEAR(measured_speed(""), 3603, 36);
  EXPECT_NEAR(measured_speed("pd: {partial_volume: linear}"), 3260, 33);
}

namespace {

struct Layered {
  Scenario sc;
  explicit Layered(const std::string& yaml) : sc(test::scenario(yaml)) {}
};

// Z = rho c_P with the discrete long-wave P speed c_P = sqrt(1.2 r_u E_PD / rho), E_PD = pi c delta^4 / 12.
double impedance(const PdBody& b, int m, double rho) {
  const double c = b.params(m, m).c;
  const double cp = std::sqrt(1.2 * b.sums.uniaxial_ratio * pmb_youngs_modulus(c, b.horizon) / rho);
  return rho * cp;
}

}  // namespace

TEST(Waves, InterfacesReflectWithTheImpedanceCoefficient) {
  // Gelcoat (top layer, z in [2H, 3H]) / CSM [H, 2H] / glass-epoxy [0, H]; a one-way pulse starts in
  // the gelcoat moving -z and meets gelcoat/CSM, then its transmitted part meets CSM/glass-epoxy.
  // The pulse is long (w = 5 delta) against the interface zone, where bonds of both sides mix.
  const double H = 0.2, w = 0.015;
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [7 mm, 7 mm, {}]}}
  spacing: 1 mm
  layers: [{{material: gelcoat, thickness: {}}}, {{material: csm, thickness: {}}}, {{material: glass_epoxy, thickness: {}}}]
  periodic: [x, y]
time: {{end: 1 ms}}
)",
                          test::kLaminateMaterials, 3 * H, H, H, H);
  Layered L(yaml);
  Simulation sim(L.sc);
  PdBody& b = sim.body();
  const int g = L.sc.material_index("gelcoat"), c = L.sc.material_index("csm"), e = L.sc.material_index("glass_epoxy");
  const double Zg = impedance(b, g, 1400), Zc = impedance(b, c, 1100), Ze = impedance(b, e, 2540);
  const double cg = Zg / 1400, cc = Zc / 1100;
  // u = A f(z + c t), v = c A f'(z + c t): a pulse moving towards -z.
  const double z0 = 2 * H + 0.5 * H, A = 1e-6;
  for (size_t i = 0; i < b.n; ++i) {
    const double x = (b.X[2][i] - z0) / w, f = std::exp(-x * x);
    b.u[2][i] = A * f;
    b.v[2][i] = cg * A * (-2 * x / w) * f;
  }
  sim.refresh_forces();
  auto peak_in = [&](double lo, double hi, bool want_max) {
    auto v = slab_velocity(b);
    double best = 0;
    for (size_t k = 0; k < v.size(); ++k) {
      const double z = b.origin.z + k * b.spacing;
      if (z < lo || z > hi) continue;
      if (want_max ? v[k] > best : v[k] < best) best = v[k];
    }
    return best;
  };
  const double gap = 4 * w;  // keep measurements clear of the interface zone
  run_until(sim, 0.1 * H / cg);
  const double vi_pos = peak_in(2 * H, 3 * H, true), vi_neg = peak_in(2 * H, 3 * H, false);
  // reflected pulse back in the gelcoat, transmitted one in the CSM, both `gap` + 3w from the interface
  const double t1 = (0.5 * H) / cg + (gap + 3 * w) / std::min(cg, cc);
  run_until(sim, t1);
  const double vr_pos = peak_in(2 * H + gap, 3 * H, true), vr_neg = peak_in(2 * H + gap, 3 * H, false);
  const double vt_pos = peak_in(H + gap, 2 * H - gap, true), vt_neg = peak_in(H + gap, 2 * H - gap, false);
  // Stress reflection coefficient R = (Z2 - Z1)/(Z2 + Z1) = -v_r/v_i; the lobes swap order on reflection.
  const double R1 = -0.5 * (vr_neg / vi_neg + vr_pos / vi_pos);
  const double R1_expect = (Zc - Zg) / (Zc + Zg);
  const double T1 = 0.5 * (vt_pos / vi_pos + vt_neg / vi_neg), T1_expect = 2 * Zg / (Zg + Zc);
  std::printf("gelcoat->CSM: R = %.4f (expected %.4f), velocity transmission %.4f (expected %.4f)\n", R1, R1_expect, T1,
              T1_expect);
  EXPECT_NEAR(R1, R1_expect, 0.03);
  EXPECT_NEAR(R1_expect, -0.23, 0.01);  // peridynamics.md section 5
  // The transmitted pulse meets CSM/glass-epoxy at z = H.
  // ... at t = 0.5 H/c_g + H/c_c, and its reflection is gap + 3w clear of it after (gap + 3w)/c_c more.
  run_until(sim, 0.5 * H / cg + H / cc + (gap + 3 * w) / cc);
  const double vr2_pos = peak_in(H + gap, 2 * H - gap, true), vr2_neg = peak_in(H + gap, 2 * H - gap, false);
  const double R2 = -0.5 * (vr2_pos / vt_neg + vr2_neg / vt_pos);
  const double R2_expect = (Ze - Zc) / (Ze + Zc);
  std::printf("CSM->glass/epoxy: R = %.4f, expected %.4f\n", R2, R2_expect);
  EXPECT_NEAR(R2, R2_expect, 0.03);
}

TEST(Energy, FreeVibrationConservesEnergy) {
  // 10,000 velocity-Verlet steps at 0.8 of the stable step, no damage: total energy within 0.1%.
  // A periodic bar vibrating in its longest longitudinal and shear modes (80 cells per wavelength:
  // the integrator's own energy oscillation, about (omega dt)^2/8, is 5e-4 here).
  const double L = 0.08;
  auto yaml = test::box_yaml(7, 7, 80, 1e-3, "glass_epoxy", "  periodic: [x, y, z]",
                             "pd: {compression: elastic}\ntime: {end: 3 ms}");
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  PdBody& b = sim.body();
  for (size_t i = 0; i < b.n; ++i) {
    const double ph = 2 * std::numbers::pi * (b.X[2][i] - b.origin.z) / L;
    b.v[2][i] = 0.5 * std::sin(ph);
    b.v[0][i] = 0.3 * std::cos(ph);
  }
  const double E0 = sim.energies().total();
  ASSERT_GT(E0, 0);
  double worst = 0;
  for (int s = 1; s <= 10000; ++s) {
    sim.step();
    if (s % 25 == 0) worst = std::max(worst, std::abs(sim.energies().total() / E0 - 1));
  }
  EXPECT_EQ(sim.broken_this_run(), 0u);
  std::printf("max relative energy deviation over 10,000 steps: %.3g\n", worst);
  EXPECT_LT(worst, 1e-3);
}

namespace {

// The largest |v_z| of the slabs within [lo, hi] (m).
double peak_speed(const PdBody& b, double lo, double hi) {
  auto v = slab_velocity(b);
  double best = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    const double z = b.origin.z + k * b.spacing;
    if (z >= lo && z <= hi) best = std::max(best, std::abs(v[k]));
  }
  return best;
}

// A one-way pulse (width w) runs down a glass/epoxy bar towards the free end z = 0; returns the
// reflected pulse's peak speed over the incident one's, and the worst energy balance error.
std::pair<double, double> reflection_off_the_end(const std::string& boundary) {
  // 2 mm lattice, a pulse ten spacings wide (little dispersion); the bar runs on far enough that
  // what moves +z is not back in the window when the reflection from z = 0 is measured.
  const double L = 0.8, w = 0.02, z0 = 0.3;
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [14 mm, 14 mm, {}]}}
  spacing: 2 mm
  material: glass_epoxy
  periodic: [x, y]
{}
time: {{end: 1 ms}}
)",
                          test::kLaminateMaterials, L, boundary);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  PdBody& b = sim.body();
  const double c = 3603, A = 1e-7;  // the lattice P-wave speed (test above)
  for (size_t i = 0; i < b.n; ++i) {
    const double x = (b.X[2][i] - z0) / w, f = std::exp(-x * x);
    b.u[2][i] = A * f;
    b.v[2][i] = c * A * (-2 * x / w) * f;
  }
  sim.refresh_forces();
  const double incident = peak_speed(b, z0 - 4 * w, z0 + 4 * w);
  const double e0 = sim.energies().total();
  double worst = 0;
  // back at z0 after 2 z0 / c: the reflection, if any, is then within z0 +- z0 / 2
  while (sim.system().time < 2 * z0 / c) {
    sim.step();
    if (sim.system().step % 100 == 0) {  // (a bond pass each)
      worst = std::max(worst, std::abs(sim.energies().total() / e0 - 1));
    }
  }
  const double reflected = peak_speed(b, 0.5 * z0, 1.5 * z0);
  std::printf("%s: reflected/incident %.4f, energy balance %.2g, absorbed %.3g of %.3g J\n",
              boundary.empty() ? "free end" : "absorbing end", reflected / incident, worst, sim.energies().absorbed,
              e0);
  return {reflected / incident, worst};
}

}  // namespace

TEST(Waves, AbsorbingLayerTakesUpAPulseInsteadOfReflectingIt) {
  // A free end returns the whole pulse; a sponge six pulse widths deep with the default damping
  // returns 6% of it (exp(-12 / 3) = 1.8% crosses the layer twice, the rest is reflected by the
  // layer's gradient), and the energy it takes out is booked (to 3e-3: the damping is split
  // from the Verlet step, so the booking is exact for the kinetic energy but the step's own
  // energy error grows by O((omega dt)^2) of what is absorbed).
  const auto [free_end, free_balance] = reflection_off_the_end("");
  EXPECT_GT(free_end, 0.9);
  EXPECT_LT(free_balance, 3e-3);
  const auto [sponge, balance] = reflection_off_the_end(
      "  boundary:\n    - {type: absorbing, point: [0, 0, 0], normal: [0, 0, 1], thickness: 120 mm}");
  EXPECT_LT(sponge, 0.08);
  EXPECT_LT(balance, 3e-3);
}

TEST(Waves, AbsorbingLayerDampsAtItsRateProfile) {
  // A body in uniform motion (no bond stretches, no forces) over one step: each particle's velocity
  // falls by exp(-c(d) dt) with c(d) = D c_p / T (1 - d/T)^2 inside the layer, not at all beyond it.
  const double T = 0.01, D = 5;
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [7 mm, 7 mm, 30 mm]}}
  spacing: 1 mm
  material: glass_epoxy
  periodic: [x, y]
  boundary:
    - {{type: absorbing, point: [0, 0, 0], normal: [0, 0, 1], thickness: {}, damping: {}}}
  initial_velocity:
    - {{type: uniform, region: {{type: all}}, velocity: [0, 0, 2 m/s]}}
time: {{end: 1 ms}}
)",
                          test::kLaminateMaterials, T, D);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const double e0 = sim.energies().kinetic;
  const double dt = sim.time_step().dt;
  sim.step();
  const PdBody& b = sim.body();
  const double cp = std::sqrt(26e9 / 2540);
  size_t inside = 0;
  for (size_t i = 0; i < b.n; ++i) {
    const double d = b.X[2][i] - 0.0, w = d < T ? 1 - d / T : 0.0;
    const double want = 2.0 * std::exp(-D * cp / T * w * w * dt);
    ASSERT_NEAR(b.v[2][i], want, 1e-12) << "particle at depth " << d;
    inside += d < T;
  }
  EXPECT_EQ(inside, 7u * 7u * 10u);
  // what left the kinetic energy is booked, exactly
  const Energies e = sim.energies();
  EXPECT_NEAR(e.kinetic + e.absorbed, e0, 1e-12 * e0);
  EXPECT_GT(e.absorbed, 0.01 * e0);
}

TEST(Waves, AbsorbingLayerFollowsAChangingStep) {
  // A body so soft (E = 1 kPa) that its bonds hardly act, in uniform motion, with a grain far away
  // so that the step adapts, and steps shortened to land on 1.05 us and on time.end: after the run
  // v = v0 exp(-c(d) t_end) in the layer whatever the steps were (each step's factor is that step's
  // exp(-c dt)). The bonds' pull is 1e-6 of v over the run; a factor kept from the longer steps
  // misses by 1e-3.
  const double T = 0.01, D = 1000, t_end = 3.33e-6;
  auto yaml = fmt::format(R"(materials:
  soft: {{density: 2540 kg/m^3, youngs_modulus: 1 kPa, poisson_ratio: 0.25, critical_stretch: 1}}
  sand: {{density: 2650 kg/m^3, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [7 mm, 7 mm, 30 mm]}}
  spacing: 1 mm
  material: soft
  periodic: [x, y]
  boundary:
    - {{type: absorbing, point: [0, 0, 0], normal: [0, 0, 1], thickness: {}, damping: {}}}
  initial_velocity:
    - {{type: uniform, region: {{type: all}}, velocity: [0, 0, 2 m/s]}}
impactors:
  - {{material: sand, diameter: 1 mm, position: [3.5 mm, 3.5 mm, 80 mm], velocity: [0, 0, 1 m/s]}}
time: {{end: {}, max_step: 1e-7 s}}
)",
                          T, D, t_end);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  std::set<double> steps;
  for (const double stop : {1.05e-6, t_end})  // (landing on 1.05 us shortens the steps before it)
    while (sim.system().time < stop * (1 - 1e-12)) {
      sim.step(stop);
      steps.insert(sim.time_step().dt);
    }
  ASSERT_GE(steps.size(), 3u) << "the step never changed, so the test shows nothing";
  const PdBody& b = sim.body();
  const double cp = std::sqrt(1e3 / 2540), t = sim.system().time;
  double worst = 0;
  for (size_t i = 0; i < b.n; ++i) {
    const double d = b.X[2][i], w = d < T ? 1 - d / T : 0.0;
    const double want = 2.0 * std::exp(-D * cp / T * w * w * t);
    worst = std::max(worst, std::abs(b.v[2][i] - want));
  }
  std::printf("%zu step sizes, worst |v - v0 exp(-c t)| = %.3g m/s, smallest factor %.3f\n", steps.size(), worst,
              std::exp(-D * cp / T * t));
  EXPECT_LT(worst, 1e-5);
}
