#pragma once
// The bond law of one PMB bond (Eq. 2, 4, 6): no loops, no state beyond its arguments.
#include <algorithm>

#include "pdlee/pd/body.hpp"

namespace pdlee {

struct PmbBond {
  // Eq. 6: the force stretch is capped at s_yc in compression (perfectly plastic plateau, path-independent).
  static double capped_stretch(double s, const BondParams& p) { return std::max(s, p.yield_stretch); }
  // Energy per unit (|xi| V_i V_j nu) of a bond at stretch s under the capped law: integral of c*g(s) ds.
  static double capped_energy(double s, const BondParams& p) {
    if (s >= p.yield_stretch) return 0.5 * p.c * s * s;
    const double y = p.yield_stretch;
    return 0.5 * p.c * y * y + p.c * y * (s - y);
  }
  // True elastic-perfectly-plastic bond: elastic stretch s - s_p, with s_p following s below s_yc.
  // Returns the elastic stretch and updates s_p (the change dissipates c*s_yc*ds_p per unit).
  static double plastic_stretch(double s, float& sp, const BondParams& p, double& dissipated) {
    double e = s - sp;
    if (e < p.yield_stretch) {
      const double new_sp = s - p.yield_stretch;
      dissipated += p.c * (-p.yield_stretch) * (sp - new_sp);
      sp = static_cast<float>(new_sp);
      e = s - sp;
    }
    return e;
  }
};

}  // namespace pdlee
