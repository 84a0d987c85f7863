#include "pdlee/pd/surface_correction.hpp"

#include <cmath>
#include <numbers>

namespace pdlee {

void apply_surface_correction(PdBody& b) {
  b.per_bond_scale = true;
  std::vector<double> m(3 * b.n, 1.0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    // Per unit c: the factor measures missing bonds only, not a change of material across an
    // interface (which the interface rule already handles).
    const double w_cont = 0.05 * std::numbers::pi * std::pow(b.horizon, 4);  // 0.6 E_PD / c per unit strain^2
    for (int d = 0; d < 3; ++d) {
      double w = 0;
      for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
        const auto& e = b.stencil[b.bond_code[k] & ~kBondBroken];
        const double nd = e.xi[d] * e.inv_r0;
        w += 0.25 * nd * nd * nd * nd * e.r0 * b.volume[b.partner(i, k)] * b.bond_scale[k];
      }
      m[3 * i + d] = w > 0 ? w_cont / w : 1.0;
    }
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
      const uint32_t j = b.partner(i, k);
      const auto& e = b.stencil[b.bond_code[k] & ~kBondBroken];
      double acc = 0;
      for (int d = 0; d < 3; ++d) {
        const double md = 0.5 * (m[3 * i + d] + m[3 * j + d]);
        const double nd = e.xi[d] * e.inv_r0 / md;
        acc += nd * nd;
      }
      b.bond_scale[k] = static_cast<float>(b.bond_scale[k] / std::sqrt(acc));
    }
  }
}

}  // namespace pdlee
