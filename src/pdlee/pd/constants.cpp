#include "pdlee/pd/constants.hpp"

#include <algorithm>

namespace pdlee {

std::vector<StencilEntry> make_stencil(double dx, double delta, PartialVolume pv) {
  std::vector<StencilEntry> st;
  const int m = static_cast<int>(std::ceil(delta / dx));
  for (int k = -m; k <= m; ++k)
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) {
        if (i == 0 && j == 0 && k == 0) continue;
        StencilEntry e{};
        e.n[0] = i;
        e.n[1] = j;
        e.n[2] = k;
        e.xi[0] = i * dx;
        e.xi[1] = j * dx;
        e.xi[2] = k * dx;
        e.r0 = std::sqrt(length2(e.xi[0], e.xi[1], e.xi[2]));  // (the observers' order of rounding)
        if (e.r0 > delta) continue;
        e.inv_r0 = 1.0 / e.r0;
        e.volume_factor = pv == PartialVolume::Linear ? partial_volume_linear(e.r0, delta, dx) : 1.0;
        st.push_back(e);
      }
  return st;
}

LatticeSums lattice_sums(const std::vector<StencilEntry>& st, double dx, double delta) {
  const double V = dx * dx * dx;
  double iso = 0, uni = 0, plane = 0, stiff = 0;
  for (const auto& e : st) {
    const double nz = e.xi[2] * e.inv_r0;
    iso += e.r0 * V * e.volume_factor;
    uni += nz * nz * nz * nz * e.r0 * V * e.volume_factor;
    stiff += V * e.volume_factor * e.inv_r0;
    // Per lattice column (area dx^2) an offset with n_z > 0 crosses a plane n_z times;
    // each broken pair releases 1/2 c s_c^2 |xi| V_i V_j nu.
    if (e.n[2] > 0) plane += e.n[2] * 0.5 * e.r0 * V * V * e.volume_factor / (dx * dx);
  }
  const double pi = std::numbers::pi, d4 = std::pow(delta, 4);
  LatticeSums s{};
  s.isotropic_ratio = (0.25 * iso) / (pi * d4 / 4.0);
  s.uniaxial_ratio = (0.25 * uni) / (0.05 * pi * d4);
  s.plane_energy_per_c_sc2 = plane;
  s.stiffness_per_c = stiff;
  return s;
}

}  // namespace pdlee
