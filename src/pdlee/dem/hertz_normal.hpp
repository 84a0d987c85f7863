#pragma once
// Hertz normal contact with restitution damping (seed paper section 2.3, Eq. 10 normal part;
// shared/reference/physics/method.md section 2, damping option 1). A value type: no loops, no
// state. Used by ContactLaw (dem/contact_law.cpp) for every sphere contact.
#include <cmath>
#include <numbers>

namespace pdlee {

struct HertzNormal {
  double Estar = 0;  // 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2
  double Rstar = 0;  // effective radius (R_s against a wall)
  double mstar = 0;  // effective mass
  double beta = 0;   // ln e / sqrt(ln^2 e + pi^2), 0 for e = 1
  bool clip_attraction = false;  // never pull (F >= 0); raises the effective restitution

  static double effective_modulus(double E1, double nu1, double E2, double nu2) {
    return 1.0 / ((1 - nu1 * nu1) / E1 + (1 - nu2 * nu2) / E2);
  }
  static double beta_of(double e) {
    if (e >= 1) return 0.0;
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }
  // Restitution damping of a spring of tangent stiffness S: C = -2 sqrt(5/6) beta sqrt(S m*)
  // (method.md option 1; normal S_n = 2 E* a, tangential K_t = 8 G* a).
  static double damping_coefficient(double beta, double stiffness, double mstar) {
    return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness * mstar);
  }
  // Elastic force (4/3) E* sqrt(R*) delta^(3/2) and its energy (8/15) E* sqrt(R*) delta^(5/2).
  [[nodiscard]] double elastic(double delta) const { return 4.0 / 3.0 * Estar * std::sqrt(Rstar * delta) * delta; }
  [[nodiscard]] double energy(double delta) const { return 8.0 / 15.0 * Estar * std::sqrt(Rstar * delta) * delta * delta; }
  // Force pushing the bodies apart, for overlap delta > 0 growing at rate delta_dot: elastic part
  // plus damping C_n delta_dot, S_n = 2 E* sqrt(R* delta).
  [[nodiscard]] double force(double delta, double delta_dot) const {
    if (delta <= 0) return 0.0;
    const double cn = damping_coefficient(beta, 2.0 * Estar * std::sqrt(Rstar * delta), mstar);
    const double f = elastic(delta) + cn * delta_dot;
    return clip_attraction && f < 0 ? 0.0 : f;
  }
  // Closed-form Hertz impact (Johnson, ch. 11) at approach speed v, e = 1.
  [[nodiscard]] double max_overlap(double v) const {
    return std::pow(15.0 * mstar * v * v / (16.0 * Estar * std::sqrt(Rstar)), 0.4);
  }
  [[nodiscard]] double contact_time(double v) const { return 2.943 * max_overlap(v) / v; }
};

}  // namespace pdlee
