#include "pdlee/dem/contact_damping.hpp"

#include <algorithm>

namespace pdlee {

RestitutionDamping RestitutionDamping::from(const ContactSpec& c) {
  // Clipping the pull at the end of a damped contact raises e: give the damping the e that,
  // clipped, comes out as the input.
  return {beta_of(c.clip_attraction && c.restitution < 1 ? invert_clipped(c.restitution) : c.restitution)};
}

double RestitutionDamping::clipped_restitution(double e_in) {
  if (e_in >= 1) return 1;
  // Dimensionless: m* = 1, (4/3) E* sqrt(R*) = 1, approach speed 1: x'' = -max(0, x^1.5 + c x^0.25 x'),
  // c = C_n / x^0.25 = -2 sqrt(5/6) beta sqrt(1.5) (S_n = 2 E* a = 1.5 x^0.5); classical RK4.
  const double c = coefficient(beta_of(e_in), 1.5, 1.0);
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

double RestitutionDamping::invert_clipped(double e) {
  if (e >= 1) return 1;
  double lo = 0, hi = e;  // clipping only raises e: the answer lies below e
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (clipped_restitution(mid) < e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace pdlee
