#include "pdlee/dem/contact_law.hpp"

#include <cmath>

#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/dem/mindlin_tangential.hpp"

namespace pdlee {

ContactLaw::ContactLaw(const ContactSpec& c)
    : lammps_(c.damping == ContactSpec::Damping::TsujiLammps2021), clip_(c.clip_attraction), mu_(c.friction), mu_roll_(c.rolling_friction) {
  if (lammps_) {
    alpha_ = tsuji_alpha(c.restitution);
  } else {
    // Clipping the pull at the end of a damped contact raises e: give the damping the e that,
    // clipped, comes out as the input.
    beta_ = HertzNormal::beta_of(clip_ && c.restitution < 1 ? invert_clipped(c.restitution) : c.restitution);
  }
}

double ContactLaw::tsuji_alpha(double e) {
  return 1.2728 + e * (-4.2783 + e * (11.087 + e * (-22.348 + e * (27.467 + e * (-18.022 + e * 4.8218)))));
}

PairForce ContactLaw::evaluate(const PairProps& p, double delta, Vec3 n, Vec3 vrel, Vec3& xi, double dt) const {
  PairForce r;
  const double delta_dot = dot(vrel, n);  // > 0 approaching
  const Vec3 vt = vrel - delta_dot * n;
  const HertzNormal hn{p.Estar, p.Rstar, p.mstar, beta_, clip_};       // Eq. 10, normal part
  const MindlinTangential mt{p.Gstar, p.Rstar, p.mstar, beta_, mu_};   // Eq. 11-12
  if (lammps_) {
    // eta_n = alpha sqrt(m* k_n) with the secant k_n = (4/3) E* a; eta_t = x_gamma eta_n, x_gamma = 1;
    // Coulomb cap on |total normal force|; LAMMPS's spring reset
    const double eta = alpha_ * std::sqrt(p.mstar * 4.0 / 3.0 * p.Estar * std::sqrt(p.Rstar * delta));
    r.fn = hn.elastic(delta) + eta * delta_dot;
    if (clip_ && r.fn < 0) r.fn = 0;
    r.ft = MindlinTangential::step(xi, n, vt, mt.stiffness(delta), eta, mu_ * std::abs(r.fn), dt, nullptr, /*damping_in_reset=*/true);
  } else {
    r.fn = hn.force(delta, delta_dot);
    r.ft = mt.force(xi, n, vt, delta, std::max(r.fn, 0.0), dt);  // the cap on the repulsive part
  }
  r.on1 = r.ft + (-r.fn) * n;
  r.stored = hn.energy(delta) + 0.5 * mt.stiffness(delta) * dot(xi, xi);
  return r;
}

Vec3 ContactLaw::rolling_torque(const PairProps& p, double fn, Vec3 n, Vec3 omega_rel, double inertia, double dt) const {
  if (mu_roll_ <= 0 || fn <= 0) return {};
  const Vec3 w = omega_rel - dot(omega_rel, n) * n;  // rolling part; twisting about n is left free
  const double wm = norm(w);
  if (wm == 0) return {};
  const double m = std::min(mu_roll_ * p.Rstar * fn, inertia * wm / dt);
  return (-m / wm) * w;
}

double ContactLaw::clipped_restitution(double e_in) {
  if (e_in >= 1) return 1;
  // Dimensionless: m* = 1, (4/3) E* sqrt(R*) = 1, approach speed 1: x'' = -max(0, x^1.5 + c x^0.25 x'),
  // c = -2 sqrt(5/6) beta sqrt(1.5); classical RK4.
  const double c = -2.0 * std::sqrt(5.0 / 6.0) * HertzNormal::beta_of(e_in) * std::sqrt(1.5);
  auto acc = [&](double x, double v) {
    if (x <= 0) return 0.0;
    const double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
    return -std::max(f, 0.0);
  };
  double x = 0, v = 1;
  const double h = 2e-4;
  for (int s = 0; s < 10000000; ++s) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (x <= 0 && v < 0) return -v;
    // clipped at the end: the bodies separate at constant speed once the force is zero
    if (v < 0 && acc(x, v) == 0) return -v;
  }
  return -v;
}

double ContactLaw::invert_clipped(double e) {
  if (e >= 1) return 1;
  double lo = 0, hi = e;  // clipping only raises e: the answer lies below e
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (clipped_restitution(mid) < e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace pdlee
