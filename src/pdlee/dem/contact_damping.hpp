#pragma once
// Damping sub-models of the sphere contact (Eq. 10-11 damping terms; method.md section 2), chosen
// by contact.damping. Each gives the normal coefficient C_n (the normal force is F_e + C_n
// delta_dot, delta_dot > 0 approaching) and the tangential one C_t (F_t gets -C_t v_t). Value
// types: their per-pair functions are inline, without loops; from() runs once per run.
#include <cmath>
#include <numbers>
#include <string_view>

#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// Restitution damping (method.md option 1): C = -2 sqrt(5/6) beta sqrt(S m*) for a spring of
// tangent stiffness S (S_n = 2 E* a normally, K_t = 8 G* a tangentially); the input e is recovered
// exactly. With contact.clip_attraction beta is built from the e that, clipped, comes out as the
// input (the clip alone would raise e = 0.5 to 0.55).
struct RestitutionDamping {
  static constexpr std::string_view name = "restitution";
  double beta = 0;  // ln e / sqrt(ln^2 e + pi^2), 0 for e = 1

  static RestitutionDamping from(const ContactSpec& c);
  static double beta_of(double e) {
    if (e >= 1) return 0.0;
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }
  static double coefficient(double beta, double stiffness, double mstar) {
    return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness * mstar);
  }
  [[nodiscard]] double normal(const HertzNormal& h, double delta) const {
    return coefficient(beta, h.tangent_stiffness(delta), h.mstar);
  }
  [[nodiscard]] double tangential(double kt, double mstar, double /*cn*/) const { return coefficient(beta, kt, mstar); }

  // Restitution that this law gives when attraction is clipped (F_n >= 0), for a beta built from
  // e_in; found by integrating the dimensionless collision (e does not depend on speed, mass, size
  // or stiffness for this law).
  static double clipped_restitution(double e_in);
  // Inverse of clipped_restitution: the e_in to give beta so that the clipped law yields e.
  static double invert_clipped(double e);
};

// What LAMMPS 29Sep2021 (Debian 20220106) `damping tsuji` computes (shared/reference/lammps/
// granular_formulas.md section 3): eta_n = alpha(e) sqrt(m* k_n) with the secant k_n = (4/3) E* a,
// and eta_t = x_gamma eta_n, x_gamma = 1. Without the later sqrt(2), e = 0.5 gives 0.616: for
// side-by-side checks with LAMMPS only (with tangential: mindlin_lammps2021).
struct TsujiLammps2021Damping {
  static constexpr std::string_view name = "tsuji_lammps2021";
  double alpha = 0;

  static TsujiLammps2021Damping from(const ContactSpec& c) { return {alpha_of(c.restitution)}; }
  static double alpha_of(double e) {
    return 1.2728 + e * (-4.2783 + e * (11.087 + e * (-22.348 + e * (27.467 + e * (-18.022 + e * 4.8218)))));
  }
  // m* (4/3) E* a written in LAMMPS's order, m* first: the rounding the LAMMPS comparison was made with
  [[nodiscard]] double normal(const HertzNormal& h, double delta) const {
    return alpha * std::sqrt(h.mstar * 4.0 / 3.0 * h.Estar * h.contact_radius(delta));
  }
  [[nodiscard]] double tangential(double /*kt*/, double /*mstar*/, double cn) const { return cn; }
};

}  // namespace pdlee
