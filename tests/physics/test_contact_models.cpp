// The contact sub-models one by one against closed forms (dem/hertz_normal.hpp, contact_damping.hpp,
// mindlin_tangential.hpp, rolling_resistance.hpp), and their registry (dem/contact_law.hpp). The
// restitution the composed law gives in an impact is tested in test_hertz.cpp and test_dem.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <type_traits>

#include "pdlee/dem/contact_law.hpp"
#include "pdlee/scenario/schema.hpp"

using namespace pdlee;

namespace {

const HertzNormal kSandOnGelcoat{HertzNormal::effective_modulus(90e9, 0.2, 7e9, 0.33), 0.25e-3, 1e-5};

}  // namespace

TEST(ContactModels, HertzForceEnergyAndStiffnessAreTheClosedForms) {
  // F = (4/3) E* sqrt(R*) delta^(3/2), its integral (8/15) E* sqrt(R*) delta^(5/2), and S_n = dF/d delta
  const HertzNormal& h = kSandOnGelcoat;
  for (double delta : {1e-8, 1e-6, 3e-5}) {
    const double a = std::sqrt(h.Rstar * delta);
    EXPECT_NEAR(h.elastic(delta) / (4.0 / 3.0 * h.Estar * std::sqrt(h.Rstar) * std::pow(delta, 1.5)), 1.0, 1e-14);
    EXPECT_NEAR(h.energy(delta) / (8.0 / 15.0 * h.Estar * std::sqrt(h.Rstar) * std::pow(delta, 2.5)), 1.0, 1e-14);
    EXPECT_DOUBLE_EQ(h.contact_radius(delta), a);
    const double e = 1e-4 * delta;  // central differences: relative error ~ (e/delta)^2
    EXPECT_NEAR((h.energy(delta + e) - h.energy(delta - e)) / (2 * e) / h.elastic(delta), 1.0, 1e-7);
    EXPECT_NEAR((h.elastic(delta + e) - h.elastic(delta - e)) / (2 * e) / h.tangent_stiffness(delta), 1.0, 1e-7);
  }
  // Johnson's impact: the kinetic energy is stored at the deepest overlap
  const double v = 30;
  EXPECT_NEAR(h.energy(h.max_overlap(v)) / (0.5 * h.mstar * v * v), 1.0, 1e-12);
}

TEST(ContactModels, RestitutionDampingIsBuiltFromTheRestitution) {
  // beta = ln e / sqrt(ln^2 e + pi^2) (method.md's values), C = -2 sqrt(5/6) beta sqrt(S m*) with
  // S_n = 2 E* a and S_t = K_t; a linear oscillator damped by C / sqrt(5/6) recovers e exactly:
  // e = exp(-pi z / sqrt(1 - z^2)), z = C / (2 sqrt(5/6) sqrt(k m)) = -beta.
  const double e[] = {0.3, 0.5, 0.7, 0.9}, beta[] = {-0.358, -0.2155, -0.1128, -0.0335};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(RestitutionDamping::beta_of(e[k]), beta[k], 5e-4) << e[k];
    const double z = RestitutionDamping::coefficient(RestitutionDamping::beta_of(e[k]), 7.0, 3.0) /
                     (2 * std::sqrt(5.0 / 6.0) * std::sqrt(7.0 * 3.0));
    EXPECT_NEAR(std::exp(-std::numbers::pi * z / std::sqrt(1 - z * z)), e[k], 1e-14) << e[k];
  }
  EXPECT_EQ(RestitutionDamping::beta_of(1.0), 0.0);
  const HertzNormal& h = kSandOnGelcoat;
  const RestitutionDamping d{RestitutionDamping::beta_of(0.5)};
  const double delta = 2e-6, kt = 1e7;
  const double c0 = -2 * std::sqrt(5.0 / 6.0) * d.beta, sn = 2 * h.Estar * std::sqrt(h.Rstar * delta);
  EXPECT_NEAR(d.normal(h, delta) / (c0 * std::sqrt(sn * h.mstar)), 1.0, 1e-14);
  EXPECT_GT(d.normal(h, delta), 0);  // the force grows while the overlap does
  EXPECT_NEAR(d.tangential(kt, h.mstar, 123.0) / (c0 * std::sqrt(kt * h.mstar)), 1.0, 1e-14);
  // from(): without the clip beta is the input's; with it, the e that the clipped law turns into the input
  ContactSpec c;
  c.restitution = 0.5;
  c.clip_attraction = false;
  EXPECT_EQ(RestitutionDamping::from(c).beta, RestitutionDamping::beta_of(0.5));
  c.clip_attraction = true;
  EXPECT_EQ(RestitutionDamping::from(c).beta, RestitutionDamping::beta_of(RestitutionDamping::invert_clipped(0.5)));
  EXPECT_LT(RestitutionDamping::from(c).beta, RestitutionDamping::beta_of(0.5));  // more damping
}

TEST(ContactModels, TsujiDampingIsLammps2021s) {
  // alpha(e) of granular_formulas.md section 3, the fit's coefficients summed by hand: at e = 1 their
  // sum, 0.0003; at 0.9 and 0.5 the powers written out. eta_n = alpha sqrt(m* (4/3) E* a), eta_t = eta_n
  const double c9[7] = {1.2728,          -4.2783 * 0.9,     11.087 * 0.81,    -22.348 * 0.729,
                        27.467 * 0.6561, -18.022 * 0.59049, 4.8218 * 0.531441};
  double a9 = 0;
  for (double t : c9) a9 += t;
  EXPECT_NEAR(TsujiLammps2021Damping::alpha_of(1.0) / 0.0003, 1.0, 1e-9);
  EXPECT_NEAR(TsujiLammps2021Damping::alpha_of(0.9) / a9, 1.0, 1e-12);
  EXPECT_NEAR(TsujiLammps2021Damping::alpha_of(0.5) / 0.340740625, 1.0, 1e-12);
  ContactSpec c;
  c.restitution = 0.5;
  const auto d = TsujiLammps2021Damping::from(c);
  const HertzNormal& h = kSandOnGelcoat;
  const double delta = 2e-6, secant = h.elastic(delta) / delta;
  EXPECT_NEAR(d.normal(h, delta) / (d.alpha * std::sqrt(h.mstar * secant)), 1.0, 1e-14);
  EXPECT_EQ(d.tangential(1e7, h.mstar, 42.0), 42.0);
}

TEST(ContactModels, MindlinSpringSticksThenSlidesAtTheCoulombCap) {
  // Sticking: F = -K_t xi - C_t v_t with xi rotated into the tangent plane (|xi| kept) and
  // stretched by v_t dt. Sliding: |F| = mu max(F_n, 0) along the trial force, and the spring
  // carries it (xi = -F / K_t); pulling (F_n < 0) leaves no friction.
  const MindlinTangential t{0.3};
  const Vec3 n{0, 0, 1}, vt{0.2, -0.1, 0};
  const double kt = 2e7, ct = 3.0, dt = 1e-9;
  Vec3 xi{1e-9, 0, 5e-10};  // out of the plane of n: rotated in
  const double mag = norm(xi);
  bool sliding = true;
  Vec3 f = t.force(xi, n, vt, kt, ct, 10.0, dt, &sliding);
  EXPECT_FALSE(sliding);
  const Vec3 xi_expect = Vec3{mag, 0, 0} + dt * vt;
  EXPECT_NEAR(norm(xi - xi_expect), 0.0, 1e-24);
  EXPECT_NEAR(norm(f - (-kt * xi_expect - ct * vt)), 0.0, 1e-15);
  // a large slip: the trial force exceeds mu F_n = 0.3 N
  Vec3 xj{};
  const Vec3 fast{30, 40, 0};
  f = t.force(xj, n, fast, kt, ct, 1.0, dt, &sliding);
  EXPECT_TRUE(sliding);
  EXPECT_NEAR(norm(f), 0.3, 1e-15);
  EXPECT_NEAR(norm(f - (-0.3 / norm(fast)) * fast), 0.0, 1e-15);  // against the slip
  EXPECT_NEAR(norm(xj - (-1.0 / kt) * f), 0.0, 1e-24);
  Vec3 xk{};
  EXPECT_EQ(norm(t.force(xk, n, fast, kt, ct, -1.0, dt)), 0.0);
  EXPECT_EQ(MindlinTangential::lever(1e-3, 2e-6), 1e-3 - 1e-6);
  EXPECT_NEAR(MindlinTangential::stiffness(1e9, 1e-4, 1e-6) / (8e9 * std::sqrt(1e-10)), 1.0, 1e-15);
  // 1/G* of two equal materials: E / (4 (2 - nu)(1 + nu)) (granular_formulas.md section 4)
  EXPECT_NEAR(MindlinTangential::effective_shear_modulus(90e9, 0.2, 90e9, 0.2) / 10.41666666666667e9, 1.0, 1e-14);
}

TEST(ContactModels, MindlinLammps2021CapsOnTheTotalForceAndResetsWithTheDamping) {
  // LAMMPS 2021: the cap is mu |F_n| (a pull still gives friction), the spring is reset to
  // -(F - F_damp) / K_t, and the contact point is at the full radius.
  const MindlinLammps2021 t{{0.3}};
  const Vec3 n{0, 0, 1}, fast{30, 40, 0};
  const double kt = 2e7, ct = 3.0, dt = 1e-9;
  Vec3 xi{};
  bool sliding = false;
  const Vec3 f = t.force(xi, n, fast, kt, ct, -1.0, dt, &sliding);
  EXPECT_TRUE(sliding);
  EXPECT_NEAR(norm(f), 0.3, 1e-15);
  const Vec3 xi_expect = (-1.0 / kt) * (f + ct * fast);
  EXPECT_NEAR(norm(xi - xi_expect), 0.0, 1e-15 * norm(xi_expect));
  EXPECT_EQ(MindlinLammps2021::lever(1e-3, 2e-6), 1e-3);
}

TEST(ContactModels, RollingTorqueIsCappedByTheSpinItCanStop) {
  // mu_r R* F_n against the rolling part of the relative spin; at most the torque that stops it in
  // one step (I |w| / dt); nothing about n (twisting), nothing without a push; none for NoRolling.
  const ConstantTorqueRolling r{0.05};
  const Vec3 n{0, 0, 1}, spin{300, -400, 77};
  const double Rstar = 1e-3, fn = 10, inertia = 1e-9, dt = 1e-9;
  Vec3 t = r.torque(Rstar, fn, n, spin, inertia, dt);
  EXPECT_NEAR(norm(t), 0.05 * Rstar * fn, 1e-18);
  EXPECT_NEAR(norm(t - (-0.05 * Rstar * fn / 500) * Vec3{300, -400, 0}), 0.0, 1e-18);
  const Vec3 slow{3e-9, -4e-9, 77};  // I |w| / dt = 5e-9 N m < mu_r R* F_n = 5e-4 N m
  t = r.torque(Rstar, fn, n, slow, inertia, dt);
  EXPECT_NEAR(norm(Vec3{slow.x, slow.y, 0} + (dt / inertia) * t), 0.0, 1e-22);  // stopped, not reversed
  EXPECT_EQ(t.z, 0.0);
  EXPECT_EQ(norm(r.torque(Rstar, -1.0, n, spin, inertia, dt)), 0.0);
  EXPECT_EQ(norm(r.torque(Rstar, fn, n, {0, 0, 5}, inertia, dt)), 0.0);  // twisting only
  EXPECT_EQ(norm(NoRolling{}.torque(Rstar, fn, n, spin, inertia, dt)), 0.0);
}

TEST(ContactModels, TheRegistryNamesAreTheSchemaChoices) {
  // One name per sub-model, the schema's choice list taken from the registry; every name builds
  // its own type; bad combinations are turned down by name.
  auto choices = [](const std::string& path) {
    for (const auto& k : schema())
      if (k.path == path) return k.choices;
    return std::vector<std::string>{};
  };
  EXPECT_EQ(choices("contact.damping"), (std::vector<std::string>{"restitution", "tsuji_lammps2021"}));
  EXPECT_EQ(choices("contact.tangential"), (std::vector<std::string>{"mindlin", "mindlin_lammps2021"}));
  EXPECT_EQ(choices("contact.rolling"), (std::vector<std::string>{"none", "constant_torque"}));
  ContactSpec c;
  c.damping = "tsuji_lammps2021";
  c.tangential = "mindlin_lammps2021";
  c.rolling = "constant_torque";
  c.rolling_friction = 0.1;
  EXPECT_FALSE(ContactLaw::rejects(c));
  ContactLaw(c).visit([](const auto& law) {
    using L = std::decay_t<decltype(law)>;
    EXPECT_TRUE((std::is_same_v<L, PairLaw<TsujiLammps2021Damping, MindlinLammps2021, ConstantTorqueRolling>>));
    if constexpr (requires { law.rolling.mu_r; }) {
      EXPECT_EQ(law.rolling.mu_r, 0.1);
    }
  });
  c.tangential = "mindlin";
  ASSERT_TRUE(ContactLaw::rejects(c));
  EXPECT_EQ(ContactLaw::rejects(c)->key, "damping");
  c = ContactSpec{};
  c.rolling_friction = 0.1;
  ASSERT_TRUE(ContactLaw::rejects(c));
  EXPECT_EQ(ContactLaw::rejects(c)->key, "rolling_friction");
  EXPECT_FALSE(ContactLaw::rejects(ContactSpec{}));
}
