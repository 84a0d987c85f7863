#pragma once
// Mindlin no-slip tangential contact with a history spring, damping and the Coulomb cap (Eq. 11,
// Eq. 12; shared/reference/physics/method.md section 2). A value type: the spring (history) is
// owned by the caller, one per contact.
#include <cmath>

#include "pdlee/core/vec3.hpp"
#include "pdlee/dem/hertz_normal.hpp"

namespace pdlee {

struct MindlinTangential {
  double Gstar = 0;  // 1/G* = 2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2
  double Rstar = 0, mstar = 0;
  double beta = 0;   // as HertzNormal::beta_of(e)
  double mu = 0;     // Coulomb friction coefficient (lambda of Eq. 12)

  static double effective_shear_modulus(double E1, double nu1, double E2, double nu2) {
    return 1.0 / (2 * (2 - nu1) * (1 + nu1) / E1 + 2 * (2 - nu2) * (1 + nu2) / E2);
  }
  [[nodiscard]] double stiffness(double delta) const { return 8.0 * Gstar * std::sqrt(Rstar * std::max(delta, 0.0)); }  // K_t = 8 G* a

  // One step of the tangential force on body 1 for overlap delta, unit normal n (from body 1 to
  // body 2), tangential slip velocity v_t of body 1's contact point relative to body 2's, normal
  // force magnitude fn >= 0. Damping C_t = -2 sqrt(5/6) beta sqrt(K_t m*).
  Vec3 force(Vec3& xi, Vec3 n, Vec3 v_t, double delta, double fn, double dt, bool* sliding = nullptr) const {
    const double kt = stiffness(delta);
    return step(xi, n, v_t, kt, HertzNormal::damping_coefficient(beta, kt, mstar), mu * fn, dt, sliding);
  }

  // The law itself for given stiffness kt, damping coefficient ct and sliding limit fmax: the spring
  // xi is kept in the current tangent plane (its magnitude preserved), stretched by v_t dt, and on
  // sliding |F_t| = fmax along the trial force. The spring then carries the whole sliding force
  // (xi = -F_t / K_t, as LIGGGHTS): were it set to -(F_t - F_damp) / K_t (Luding's reset, LAMMPS's,
  // damping_in_reset), a damping force above the cap would leave the spring pointing along the slip
  // and the friction would push the grain forward in the next step (10% less friction impulse for a
  // 2 mm grain at e = 0.5, tests/physics/test_dem.cpp).
  static Vec3 step(Vec3& xi, Vec3 n, Vec3 v_t, double kt, double ct, double fmax, double dt, bool* sliding = nullptr,
                   bool damping_in_reset = false) {
    const double mag = norm(xi);
    xi -= dot(xi, n) * n;  // rotate into the tangent plane
    const double m2 = norm(xi);
    if (m2 > 0) xi = (mag / m2) * xi;
    xi += dt * v_t;
    const Vec3 fd = -ct * v_t;
    Vec3 f = -kt * xi + fd;
    const double fm = norm(f);
    if (sliding) *sliding = false;
    if (fm > fmax && fm > 0) {
      f = (fmax / fm) * f;
      if (kt > 0) xi = (-1.0 / kt) * (damping_in_reset ? f - fd : f);
      if (sliding) *sliding = true;
    }
    return f;
  }
};

}  // namespace pdlee
