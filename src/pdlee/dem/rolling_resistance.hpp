#pragma once
// Rolling-resistance sub-models of the sphere contact, chosen by contact.rolling (not in the
// paper: off by default). Each gives the torque on body 1 for the relative spin
// omega_rel = omega_1 - omega_2; body 2 gets the opposite. Value types without loops.
#include <algorithm>
#include <string_view>

#include "pdlee/core/vec3.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct NoRolling {
  static constexpr std::string_view name = "none";
  static NoRolling from(const ContactSpec& /*c*/) { return {}; }
  [[nodiscard]] Vec3 torque(double /*Rstar*/, double /*fn*/, Vec3 /*n*/, Vec3 /*omega_rel*/, double /*inertia*/,
                            double /*dt*/) const {
    return {};
  }
};

// Constant torque (Ai et al. 2011, type A): mu_r R* F_n against the tangential part of omega_rel
// (twisting about n is left free), limited to the torque that would stop the relative rolling
// within this step (no chatter); nothing while the normal force does not push.
struct ConstantTorqueRolling {
  static constexpr std::string_view name = "constant_torque";
  double mu_r = 0;

  static ConstantTorqueRolling from(const ContactSpec& c) { return {c.rolling_friction}; }
  [[nodiscard]] Vec3 torque(double Rstar, double fn, Vec3 n, Vec3 omega_rel, double inertia, double dt) const {
    if (mu_r <= 0 || fn <= 0) return {};
    const Vec3 w = omega_rel - dot(omega_rel, n) * n;
    const double wm = norm(w);
    if (wm == 0) return {};
    const double m = std::min(mu_r * Rstar * fn, inertia * wm / dt);
    return (-m / wm) * w;
  }
};

}  // namespace pdlee
