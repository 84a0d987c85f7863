#pragma once
// Closed-form PMB constants (paper section 2.1) and sums over the simple cubic lattice stencil.
#include <cmath>
#include <numbers>
#include <vector>

#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// Eq. 3: c = 15 E / (pi delta^4 (1 + nu)) (shear-modulus calibration).
inline double micromodulus_paper(double E, double nu, double delta) {
  return 15.0 * E / (std::numbers::pi * std::pow(delta, 4) * (1.0 + nu));
}
// c = 18 K / (pi delta^4), K = E / (3 (1 - 2 nu)) (bulk-modulus calibration, Silling & Askari 2005).
inline double micromodulus_bulk(double E, double nu, double delta) {
  const double K = E / (3.0 * (1.0 - 2.0 * nu));
  return 18.0 * K / (std::numbers::pi * std::pow(delta, 4));
}
// Eq. 5: s_c = sqrt(10 G_c / (pi c delta^5)) and its inverse.
inline double critical_stretch_from_energy(double Gc, double c, double delta) {
  return std::sqrt(10.0 * Gc / (std::numbers::pi * c * std::pow(delta, 5)));
}
inline double fracture_energy_from_stretch(double sc, double c, double delta) {
  return std::numbers::pi * c * std::pow(delta, 5) * sc * sc / 10.0;
}
// Young's modulus of the continuum PMB (nu = 1/4): E = pi c delta^4 / 12.
inline double pmb_youngs_modulus(double c, double delta) { return std::numbers::pi * c * std::pow(delta, 4) / 12.0; }

// LAMMPS's linear partial-volume factor: 1 below delta - dx/2, falling to 1/2 at delta.
inline double partial_volume_linear(double r0, double delta, double dx) {
  if (r0 <= delta - 0.5 * dx) return 1.0;
  return (delta + 0.5 * dx - r0) / dx;
}

struct StencilEntry {
  int n[3];
  double xi[3];  // reference bond vector
  double r0, inv_r0;
  double volume_factor;  // partial-volume factor (1 without)
};

// |v|^2 in one fixed order of rounding, x^2 + (y^2 + z^2), fused where the machine fuses. The
// stencil's r0 and every bond length measured from a displacement difference (the kernels' scalar
// paths, the observers, AVX-512 alike) use it, so an undeformed bond has r = r0 and s = 0 exactly.
// (The tiled force kernel's rsqrt14 estimate is not exact: its rest forces are rounding noise.)
inline double length2(double x, double y, double z) {
#if defined(FP_FAST_FMA) || defined(__FMA__)
  return std::fma(x, x, std::fma(y, y, z * z));
#else
  return x * x + (y * y + z * z);
#endif
}

// All lattice offsets n != 0 with |n| dx <= delta, ordered by (nz, ny, nx) so that neighbours are
// visited in memory order.
std::vector<StencilEntry> make_stencil(double dx, double delta, PartialVolume pv);

// Sums over a bulk (interior) lattice point, per unit c, giving the discrete/continuum ratios.
struct LatticeSums {
  double isotropic_ratio;         // W_lattice / W_continuum under isotropic strain
  double uniaxial_ratio;          // same under uniaxial strain (long-wave P-wave modulus)
  double plane_energy_per_c_sc2;  // G_lattice = c s_c^2 * this (energy to cut every bond crossing a plane)
  double stiffness_per_c;         // sum_j V_j nu_j / |xi| (Silling-Askari time step)
};
LatticeSums lattice_sums(const std::vector<StencilEntry>& stencil, double dx, double delta);

}  // namespace pdlee
