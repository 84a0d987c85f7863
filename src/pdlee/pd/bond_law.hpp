#pragma once
// The PD bond laws (Eq. 2, 4-6) and the short-range repulsion of crushed pairs, each a value type
// with no loops and no state beyond its arguments, written once for one bond (double: the row
// kernels, the scalar observers) and for the eight lanes of a tile (Lanes, core/lanes.hpp). The
// tiled and row force kernels and the observers take the law as a template parameter; the one
// place that maps the scenario's choice to a type is with_bond_law below. A new law is one type
// here, one case there and one schema choice (docs/extending.md).
//
// Per unit of c |xi| V_i V_j w (w: the partial-volume and surface factor of the bond) a law gives
//   force_stretch(s, s_yc)  the stretch whose c-multiple is the bond force (Eq. 2, 6),
//   energy(s, s_yc)         the energy the bond stores, the integral of force_stretch over s,
// and its failure rule: breaks(...) and released_stretch(...), the stretch at which the energy a
// break releases is booked. Laws with plastic_history act on the elastic stretch s - s_p.
#include <cstdint>

#include "pdlee/core/lanes.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// Eq. 2 times the volumes and the bond factor: |f| = c V_i V_j s_f w, cvv = c V_i V_j. The kernels
// give it its direction, the bond vector over r.
template <class V>
inline V bond_force_magnitude(V cvv, V sf, V w) {
  return cvv * (sf * w);
}
// The energy a bond of energy g (per unit c, the law's energy()) stores, half of it: each bond's
// energy is booked half at each end.
template <class V>
inline V half_bond_energy(V cvv, V w, V g, V r0) {
  return (V(0.5) * r0) * ((cvv * w) * g);
}
// A broken bond releases 1/2 c s_b^2 |xi| V_i V_j w (s_b: released_stretch), half booked at each end.
inline double half_released_energy(double c, double sb, double r0, double w, double vv) {
  return 0.25 * c * sb * sb * r0 * w * vv;
}

// Linear elastic PMB bond, the own failure rule: a bond past s_c (Eq. 5) breaks before it acts and
// releases what it held at s_c, 1/2 c s_c^2 (what Eq. 5 calibrates against G_c; a step's overshoot
// past s_c was never exerted, so booking it would create energy).
struct ElasticBond {
  static constexpr bool uses_yield = false;           // reads s_yc
  static constexpr bool breaks_before_acting = true;  // own rule; false: the LAMMPS rule
  static constexpr bool plastic_history = false;      // per-bond plastic stretch (PlasticBond::yield)
  template <class V>
  static V force_stretch(V s, V /*s_yc*/) {
    return s;
  }
  template <class V>
  static V energy(V s, V /*s_yc*/) {
    return V(0.5) * (s * s);
  }
  template <class V>
  static auto breaks(V s, V critical_stretch) {
    return greater(s, critical_stretch);
  }
  static double released_stretch(double /*s*/, double critical_stretch) { return critical_stretch; }
};

// Eq. 6, as printed: the force stretch is capped at s_yc in compression (a perfectly plastic
// plateau, path-independent: unloading returns along it, so its energy is int f ds and no plastic
// work is done).
struct CappedBond : ElasticBond {
  static constexpr bool uses_yield = true;
  template <class V>
  static V force_stretch(V s, V s_yc) {
    return max(s, s_yc);
  }
  // below s_yc the energy grows linearly: s_yc^2 / 2 + s_yc (s - s_yc)
  template <class V>
  static V energy(V s, V s_yc) {
    return select(less(s, s_yc), s_yc * fmadd(V(0.5), s_yc, s - s_yc), V(0.5) * (s * s));
  }
};

// Eq. 6 read as elastic-perfectly-plastic: the plastic stretch s_p follows s below s_yc and stays on
// unloading; the bond acts and fails on its elastic stretch s - s_p (a set does not make it
// stronger). The kernels pass s - s_p to force_stretch, energy and breaks. The set is stored as a
// float per bond (the tiles' slot, or each directed copy in the rows).
struct PlasticBond : ElasticBond {
  static constexpr bool uses_yield = true;
  static constexpr bool plastic_history = true;
  template <class V>
  struct Yield {
    V sp;       // the set after the step (a float value)
    V elastic;  // s - sp, the stretch the bond acts with
    V work;     // the work of the move, s_yc (sp' - sp) >= 0, per unit c |xi| V_i V_j w like energy()
  };
  // Moves s_p to keep the elastic stretch s - s_p >= s_yc (to the float nearest s - s_yc).
  template <class V>
  static Yield<V> yield(V s, V sp, V s_yc) {
    const auto moves = less(s - sp, s_yc);
    const V to = s - s_yc;
    const V sp1 = select(moves, round_to_float(to), sp);
    return {sp1, s - sp1, select(moves, s_yc * (to - sp), V(0.0))};
  }
};

// LAMMPS peri/pmb (pd.failure: lammps; elastic compression): every intact bond acts, then fails if
// s > min(s0_i, s0_j) of the previous step, releasing 1/2 c s^2 at its stretch; afterwards
// s0_i = s00 - alpha * (the smallest stretch of i's bonds intact at the start of the step).
struct LammpsBond : ElasticBond {
  static constexpr bool breaks_before_acting = false;
  template <class V>
  static auto breaks(V s, V s0_i, V s0_j) {
    return greater(s, min(s0_i, s0_j));
  }
  static double released_stretch(double s, double /*s00*/) { return s; }
  static double next_s0(double s00, double alpha, double smallest_stretch) { return s00 - alpha * smallest_stretch; }
};

// The short-range repulsion of two particles closer than d0 (pd/contact.hpp; the bond kernels apply
// it to crushed bonded pairs): k (d0 - r) pushing them apart, k = contact stiffness x V_i V_j.
struct LinearRepulsion {
  template <class V>
  static V force_magnitude(V k, V d0, V r) {
    return k * (d0 - r);
  }
  // 1/2 k (d0 - r)^2: as the contact list sums it per pair, and as the tiles sum it per lane
  static double energy(double k, double d0, double r) { return 0.5 * k * (d0 - r) * (d0 - r); }
#ifdef PDLEE_LANES
  static Lanes energy(Lanes k, Lanes d0, Lanes r) {
    const Lanes gap = d0 - r;
    return (Lanes(0.5) * k) * (gap * gap);
  }
#endif
};

// The law of a compression choice (pd.compression), for kernels written as templates on it.
template <class F>
decltype(auto) with_bond_law(Compression law, F&& f) {
  switch (law) {
    case Compression::Capped: return f(CappedBond{});
    case Compression::Plastic: return f(PlasticBond{});
    case Compression::Elastic: break;
  }
  return f(ElasticBond{});
}

}  // namespace pdlee
