// Hertz normal contact of a sphere on a wall against closed-form impact theory
// (validation.md section A), and the restitution of the damped law (section G).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "pdlee/dem/contact_law.hpp"

using namespace pdlee;

namespace {

struct Impact {
  double peak_force = 0, max_overlap = 0, duration = 0, rebound = 0;
};

// Sphere of mass m = h.mstar hits a wall at speed v, the normal force of the pair law with the
// restitution damping d; velocity Verlet with `steps_per_contact` steps over the Hertz contact
// time; the end of contact is interpolated between the last two steps.
Impact integrate(const HertzNormal& h, RestitutionDamping d, bool clip, double v, int steps_per_contact) {
  const PairLaw<RestitutionDamping, MindlinTangential, NoRolling> law{d, {}, {}, clip};
  const PairProps p{h.Estar, 0, h.Rstar, h.mstar};
  const double m = h.mstar, dt = h.contact_time(v) / steps_per_contact;
  Vec3 xi;
  double x = 0, vel = v, f = 0, t = 0;  // x = overlap, vel = d(overlap)/dt
  Impact r;
  bool touched = false;
  for (int s = 0; s < 100 * steps_per_contact; ++s) {
    vel += 0.5 * dt * (-f / m);
    const double x_old = x;
    x += dt * vel;
    t += dt;
    // the damping force needs the velocity at the new time: use the half-step value (second order here)
    f = x > 0 ? law.evaluate(p, x, {0, 0, 1}, {0, 0, vel}, xi, dt).fn : 0.0;
    vel += 0.5 * dt * (-f / m);
    if (x > 0) touched = true;
    r.peak_force = std::max(r.peak_force, f);
    r.max_overlap = std::max(r.max_overlap, x);
    if (touched && x <= 0) {
      r.duration = t - dt * (x / (x - x_old));  // linear interpolation of the zero crossing
      r.rebound = -vel;
      return r;
    }
  }
  return r;
}

}  // namespace

TEST(Hertz, SphereOnWallMatchesImpactTheory) {
  struct Case {
    const char* what;
    double R, rho, Es, nus, Ew, nuw, v, overlap, force, time;  // expected from validation.md section A
  };
  const Case cases[] = {
      {"section 3.1 sphere on elastic half-space", 0.05, 1100, 1e8, 0.25, 1e8, 0.25, 0.01, 29.00e-6, 2.483, 8.535e-3},
      {"2 mm sand on gelcoat, 70 m/s", 1e-3, 2650, 90e9, 0.2, 7e9, 0.33, 70, 137.7e-6, 494, 5.79e-6},
      {"2 mm sand on gelcoat, 30 m/s", 1e-3, 2650, 90e9, 0.2, 7e9, 0.33, 30, 69.9e-6, 179, 6.86e-6},
      {"2 mm sand on glass/epoxy, 70 m/s", 1e-3, 2650, 90e9, 0.2, 26e9, 0.25, 70, 89.3e-6, 761, 3.75e-6},
  };
  for (const auto& c : cases) {
    HertzNormal law;
    law.Estar = HertzNormal::effective_modulus(c.Es, c.nus, c.Ew, c.nuw);
    law.Rstar = c.R;
    const double m = c.rho * 4.0 / 3.0 * std::numbers::pi * c.R * c.R * c.R;
    law.mstar = m;
    const Impact r = integrate(law, {}, false, c.v, 400);
    // validation.md quotes 3-4 significant digits: 1% is the tolerance
    EXPECT_NEAR(r.max_overlap / c.overlap, 1.0, 0.01) << c.what;
    EXPECT_NEAR(r.peak_force / c.force, 1.0, 0.01) << c.what;
    EXPECT_NEAR(r.duration / c.time, 1.0, 0.01) << c.what;
    EXPECT_NEAR(r.rebound / c.v, 1.0, 1e-3) << c.what;  // e = 1: elastic
  }
}

TEST(Hertz, RestitutionEqualsTheInputAtAnySpeed) {
  // without clipping the measured e equals the input (+-1%), at 1 and 70 m/s; with the F >= 0 clip
  // it reads 0.397 / 0.550 / 0.718 / 0.902 for 0.3 / 0.5 / 0.7 / 0.9 (validation.md section G)
  const double clipped[] = {0.397, 0.550, 0.718, 0.902};
  const double inputs[] = {0.3, 0.5, 0.7, 0.9};
  for (int k = 0; k < 4; ++k)
    for (double v : {1.0, 70.0})
      for (bool clip : {false, true}) {
        HertzNormal law;
        law.Estar = HertzNormal::effective_modulus(90e9, 0.2, 7e9, 0.33);
        law.Rstar = 1e-3;
        const double m = 2650 * 4.0 / 3.0 * std::numbers::pi * 1e-9;
        law.mstar = m;
        const Impact r = integrate(law, {RestitutionDamping::beta_of(inputs[k])}, clip, v, 2000);
        const double expect = clip ? clipped[k] : inputs[k];
        EXPECT_NEAR(r.rebound / v / expect, 1.0, 0.01) << "e = " << inputs[k] << " v = " << v << " clip " << clip;
      }
}

#include "pdlee/core/vec3.hpp"
#include "pdlee/dem/mindlin_tangential.hpp"

namespace {

// Sand on gelcoat (Table 3), the effective moduli written out: 1/E* = sum (1 - nu^2)/E,
// 1/G* = sum 2 (2 - nu)(1 + nu)/E.
const double kEstar = 1.0 / ((1 - 0.2 * 0.2) / 90e9 + (1 - 0.33 * 0.33) / 7e9);
const double kGstar = 1.0 / (2 * (2 - 0.2) * (1 + 0.2) / 90e9 + 2 * (2 - 0.33) * (1 + 0.33) / 7e9);

}  // namespace

TEST(Hertz, StoredEnergyIsTheWorkOfTheElasticForce) {
  // HertzNormal::energy (what the contact books as stored, and the energy balance subtracts) against
  // the work of the elastic force (4/3) E* sqrt(R*) x^(3/2) from 0 to delta, midpoint rule on 1e5
  // intervals (error below 1e-9 here): 1e-6.
  HertzNormal law;
  law.Estar = kEstar;
  law.Rstar = 1e-3 / 3;
  for (const double delta : {1e-8, 1e-5, 1.4e-4}) {
    const int n = 100000;
    double work = 0;
    for (int k = 0; k < n; ++k) work += law.elastic((k + 0.5) * delta / n) * delta / n;
    EXPECT_NEAR(law.energy(delta) / work, 1.0, 1e-6) << "delta = " << delta;
  }
}

TEST(Hertz, StickingTangentialSpringRingsAtTheMindlinFrequencyAndDamping) {
  // Eq. 11 alone at a fixed overlap and without sliding (mu = 10): a body of mass m on the tangential
  // spring K_t = 8 G* a, a = sqrt(R* delta), with the damping C_t = -2 sqrt(5/6) beta sqrt(K_t m), is a
  // damped oscillator x'' = -(K_t x + |C_t| x') / m. Its zero crossings are pi / w_d apart, w_d =
  // w_0 sqrt(1 - z^2), w_0 = sqrt(K_t / m), z = sqrt(5/6) |beta|, and each period its swing falls by
  // exp(-2 pi z / sqrt(1 - z^2)). Leapfrog with 1e5 steps per period (the spring advanced by the
  // half-step velocity), over three periods: 1e-3.
  const double R = 1e-3, m = 2650 * 4.0 / 3.0 * std::numbers::pi * R * R * R, delta = 1e-5;
  for (const double e : {1.0, 0.5}) {
    const MindlinTangential law{10.0};  // mu = 10: never slides
    const double kt = MindlinTangential::stiffness(kGstar, R, delta);
    const double ct = RestitutionDamping{RestitutionDamping::beta_of(e)}.tangential(kt, m, 0);
    const double w0 = std::sqrt(8 * kGstar * std::sqrt(R * delta) / m);
    const double z = std::sqrt(5.0 / 6.0) * std::abs(RestitutionDamping::beta_of(e)), wd = w0 * std::sqrt(1 - z * z);
    const double dt = 2 * std::numbers::pi / wd / 1e5;
    Vec3 xi;
    double x = 0, v = 0.01, f = 0, t = 0, x_old = 0, v_old = v;
    std::vector<double> crossings, peaks;  // upward zero crossings of x; maxima of x
    while (crossings.size() < 4) {
      v += 0.5 * dt * f / m;
      x += dt * v;
      t += dt;
      f = law.force(xi, {0, 0, -1}, {v, 0, 0}, kt, ct, 1e3, dt).x;  // (xi follows x exactly)
      v += 0.5 * dt * f / m;
      if (x_old < 0 && x >= 0) crossings.push_back(t - dt * x / (x - x_old));
      if (v_old > 0 && v <= 0) peaks.push_back(x);
      x_old = x;
      v_old = v;
    }
    const double period = (crossings[3] - crossings[0]) / 3;
    EXPECT_NEAR(period / (2 * std::numbers::pi / wd), 1.0, 1e-3) << "e = " << e;
    const double decay = std::exp(-2 * std::numbers::pi * z / std::sqrt(1 - z * z));  // per period
    EXPECT_NEAR(peaks[3] / peaks[0] / (decay * decay * decay), 1.0, 1e-3) << "e = " << e;
  }
}

TEST(Hertz, ObliqueImpactInGrossSlidingOnAWall) {
  // 2 mm sand on a gelcoat wall z = 0, e = 1, mu = 0.3, v_t / v_n = 3 (> 7/2 mu (1 + e) = 2.1: slides
  // throughout). Theory (validation.md section G): delta v_t = mu (1 + e) v_n, spin 5 delta v_t / (2R).
  const double R = 1e-3, rho = 2650, vn = 1, vt = 3, mu = 0.3;  // delta_max = 4.6 um: delta / R < 1%
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R, I = 0.4 * m * R * R;
  HertzNormal nl;
  nl.Estar = HertzNormal::effective_modulus(90e9, 0.2, 7e9, 0.33);
  nl.Rstar = R;
  nl.mstar = m;
  const double Gstar = MindlinTangential::effective_shear_modulus(90e9, 0.2, 7e9, 0.33);
  const MindlinTangential tl{mu};
  const double dt = nl.contact_time(vn) / 2000;
  Vec3 x{0, 0, R}, v{vt, 0, -vn}, w{0, 0, 0}, xi{0, 0, 0};
  const Vec3 n{0, 0, -1};    // from the sphere to the wall
  double lever_impulse = 0;  // integral of (R - delta/2) |F_t| dt
  bool all_capped = true, touched = false;
  for (int s = 0; s < 100000; ++s) {
    const double delta = R - x.z;
    if (delta <= 0 && touched) break;
    Vec3 f{0, 0, 0}, torque{0, 0, 0};
    if (delta > 0) {
      touched = true;
      const double fn = nl.elastic(delta);
      const double lever = R - 0.5 * delta;
      const Vec3 vc = v + cross(w, lever * n);  // contact point of the sphere
      const Vec3 vslip = vc - dot(vc, n) * n;   // wall at rest
      bool sliding = false;
      const Vec3 ft = tl.force(xi, n, vslip, MindlinTangential::stiffness(Gstar, R, delta), 0.0, fn, dt, &sliding);
      all_capped = all_capped && norm(ft) <= mu * fn * (1 + 1e-12);
      f = ft + (-fn) * n;
      torque = cross(lever * n, ft);
      lever_impulse += lever * norm(ft) * dt;
    }
    // symplectic Euler is enough here: the quantities are impulses, integrated with the same forces
    v += (dt / m) * f;
    w += (dt / I) * torque;
    x += dt * v;
  }
  ASSERT_TRUE(touched);
  EXPECT_TRUE(all_capped);
  const double dvt = vt - v.x, e_meas = v.z / vn;
  EXPECT_NEAR(dvt / (mu * (1 + e_meas) * vn), 1.0, 0.01);
  EXPECT_NEAR(std::abs(w.y) / (lever_impulse / I), 1.0, 1e-9);  // spin = integral of the lever x |F_t| / I
  EXPECT_NEAR(std::abs(w.y) / (5 * dvt / (2 * R)), 1.0, 0.01);  // delta/R < 1%: rigid-sphere value
}
