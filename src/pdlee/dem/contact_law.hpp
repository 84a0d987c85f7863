#pragma once
// The DEM pair law used for every contact of a rigid sphere: with a PD particle, another sphere or
// a wall (Eq. 10-12; shared/reference/physics/method.md section 2). Hertz normal force with
// damping, Mindlin tangential history spring with damping and the Coulomb cap, optional rolling
// resistance. Two damping forms:
//  - restitution (default): C_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_n = 2 E* a, and the same with
//    K_t = 8 G* a tangentially; the input e is recovered exactly (method.md option 1). With
//    clip_attraction the damping parameter is chosen so that the clipped law still gives e
//    (the clip alone would raise e = 0.5 to 0.55).
//  - tsuji_lammps2021: what LAMMPS 29Sep2021 (Debian 20220106) `damping tsuji` computes,
//    eta_n = alpha(e) sqrt(m* k_n), k_n = (4/3) E* a, eta_t = eta_n, the Coulomb cap on the total
//    normal force, contact-point velocities with the full radii (granular_formulas.md); e = 0.5
//    then gives 0.616. For side-by-side checks with LAMMPS only.
#include "pdlee/core/vec3.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct PairProps {
  double Estar = 0, Gstar = 0, Rstar = 0, mstar = 0;
};

struct PairForce {
  Vec3 on1;           // total force on body 1 (normal + tangential)
  Vec3 ft;            // its tangential part
  double fn = 0;      // normal force, > 0 pushes the bodies apart
  double stored = 0;  // elastic energy held by the contact: Hertz (8/15) E* sqrt(R*) delta^(5/2) + 1/2 K_t |xi|^2
};

class ContactLaw {
 public:
  ContactLaw() = default;
  explicit ContactLaw(const ContactSpec& c);

  // Pair force for overlap delta > 0, unit normal n from body 1 to body 2, and vrel, the velocity
  // of body 1's contact point relative to body 2's. xi is the contact's tangential spring.
  [[nodiscard]] PairForce evaluate(const PairProps& p, double delta, Vec3 n, Vec3 vrel, Vec3& xi, double dt) const;
  // Rolling-resistance torque on body 1 (constant-torque model, Ai et al. 2011 type A):
  // -mu_r R* |F_n| along the tangential part of omega_rel = omega_1 - omega_2, limited to the torque
  // that would stop the relative rolling within this step (no chatter). Zero when mu_r = 0.
  [[nodiscard]] Vec3 rolling_torque(const PairProps& p, double fn, Vec3 n, Vec3 omega_rel, double inertia, double dt) const;
  // Lever arm for contact-point velocities: R - delta/2, or R under the LAMMPS rule.
  [[nodiscard]] double velocity_lever(double R, double delta) const { return lammps_ ? R : R - 0.5 * delta; }
  [[nodiscard]] double damping_beta() const { return beta_; }
  [[nodiscard]] bool lammps_rule() const { return lammps_; }

  // Restitution that the restitution-damping law gives when attraction is clipped (F_n >= 0), for a
  // damping parameter built from e_in; found by integrating the dimensionless collision (e does not
  // depend on speed, mass, size or stiffness for this law).
  static double clipped_restitution(double e_in);
  // Inverse of clipped_restitution: the e_in to give the damping so that the clipped law yields e.
  static double invert_clipped(double e);
  // LAMMPS 2021's Tsuji polynomial alpha(e) (without the later sqrt(2)).
  static double tsuji_alpha(double e);

 private:
  bool lammps_ = false, clip_ = false;
  double beta_ = 0, alpha_ = 0, mu_ = 0, mu_roll_ = 0;
};

}  // namespace pdlee
