#pragma once
// Tangential sub-models of the sphere contact, chosen by contact.tangential: the Mindlin no-slip
// history spring with damping (Eq. 11) and the Coulomb cap (Eq. 12; method.md section 2). Value
// types: the spring xi (history) is owned by the caller, one per contact. The variants differ in
// what the cap is taken on, how the spring is reset on sliding and where the contact point is.
#include <algorithm>
#include <cmath>
#include <string_view>

#include "pdlee/core/vec3.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// pdlee's law: the cap on the repulsive normal force, the contact point at R - delta/2, and on
// sliding the spring carries the whole sliding force (xi = -F_t / K_t, as LIGGGHTS): were it set
// to -(F_t - F_damp) / K_t (Luding's reset, LAMMPS's), a damping force above the cap would leave
// the spring pointing along the slip and the friction would push the grain forward in the next
// step (10% less friction impulse for a 2 mm grain at e = 0.5, tests/physics/test_dem.cpp).
struct MindlinTangential {
  static constexpr std::string_view name = "mindlin";
  double mu = 0;  // Coulomb friction coefficient (lambda of Eq. 12)

  static MindlinTangential from(const ContactSpec& c) { return {c.friction}; }
  // 1/G* = 2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2
  static double effective_shear_modulus(double E1, double nu1, double E2, double nu2) {
    return 1.0 / (2 * (2 - nu1) * (1 + nu1) / E1 + 2 * (2 - nu2) * (1 + nu2) / E2);
  }
  // K_t = 8 G* a (Eq. 11)
  static double stiffness(double Gstar, double Rstar, double delta) {
    return 8.0 * Gstar * std::sqrt(Rstar * std::max(delta, 0.0));
  }
  // Lever arm of a body of radius R for its contact-point velocity.
  static double lever(double R, double delta) { return R - 0.5 * delta; }
  // Tangential force on body 1 for the unit normal n (from body 1 to body 2), the slip velocity
  // v_t of body 1's contact point relative to body 2's, stiffness kt, damping coefficient ct and
  // normal force fn (> 0 pushes apart).
  Vec3 force(Vec3& xi, Vec3 n, Vec3 v_t, double kt, double ct, double fn, double dt, bool* sliding = nullptr) const {
    return step<false>(xi, n, v_t, kt, ct, mu * std::max(fn, 0.0), dt, sliding);
  }

  // The law itself for a sliding limit fmax: the spring is kept in the current tangent plane (its
  // magnitude preserved), stretched by v_t dt, and on sliding |F_t| = fmax along the trial force,
  // the spring reset to it with (damping_in_reset) or without the damping force. Out of line: so
  // GCC fuses the same multiplies and adds as in the law before the sub-models (same bits).
  template <bool damping_in_reset>
  [[gnu::noinline]] static Vec3 step(Vec3& xi, Vec3 n, Vec3 v_t, double kt, double ct, double fmax, double dt,
                                     bool* sliding) {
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

// What LAMMPS 29Sep2021 `tangential mindlin` computes (granular_formulas.md section 4): the cap on
// |total normal force|, the spring reset with the damping force (Luding), contact-point
// velocities with the full radii. For side-by-side checks with LAMMPS.
struct MindlinLammps2021 : MindlinTangential {
  static constexpr std::string_view name = "mindlin_lammps2021";

  static MindlinLammps2021 from(const ContactSpec& c) { return {MindlinTangential::from(c)}; }
  static double lever(double R, double /*delta*/) { return R; }
  Vec3 force(Vec3& xi, Vec3 n, Vec3 v_t, double kt, double ct, double fn, double dt, bool* sliding = nullptr) const {
    return step<true>(xi, n, v_t, kt, ct, mu * std::abs(fn), dt, sliding);
  }
};

}  // namespace pdlee
