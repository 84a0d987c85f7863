#pragma once
// Hertz normal contact, the elastic part of Eq. 10 (seed paper section 2.3; shared/reference/physics/
// method.md section 2): the normal sub-model of every sphere contact, composed with a damping, a
// tangential and a rolling sub-model by PairLaw (dem/contact_law.hpp). A value type: no loops, no state.
#include <cmath>

namespace pdlee {

struct HertzNormal {
  double Estar = 0;  // 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2
  double Rstar = 0;  // effective radius (R_s against a wall)
  double mstar = 0;  // effective mass (for the damping and the closed-form impact)

  static double effective_modulus(double E1, double nu1, double E2, double nu2) {
    return 1.0 / ((1 - nu1 * nu1) / E1 + (1 - nu2 * nu2) / E2);
  }
  [[nodiscard]] double contact_radius(double delta) const { return std::sqrt(Rstar * delta); }  // a
  // Elastic force (4/3) E* sqrt(R*) delta^(3/2) and its energy (8/15) E* sqrt(R*) delta^(5/2).
  [[nodiscard]] double elastic(double delta) const { return 4.0 / 3.0 * Estar * contact_radius(delta) * delta; }
  [[nodiscard]] double energy(double delta) const { return 8.0 / 15.0 * Estar * contact_radius(delta) * delta * delta; }
  // Tangent stiffness S_n = dF/d delta = 2 E* a (the restitution damping's spring).
  [[nodiscard]] double tangent_stiffness(double delta) const { return 2.0 * Estar * contact_radius(delta); }
  // Closed-form Hertz impact (Johnson, ch. 11) at approach speed v, e = 1.
  [[nodiscard]] double max_overlap(double v) const {
    return std::pow(15.0 * mstar * v * v / (16.0 * Estar * std::sqrt(Rstar)), 0.4);
  }
  [[nodiscard]] double contact_time(double v) const { return 2.943 * max_overlap(v) / v; }
};

}  // namespace pdlee
