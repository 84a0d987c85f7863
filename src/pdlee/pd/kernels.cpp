#include "pdlee/pd/kernels.hpp"

#include <cmath>

#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/pmb_bond.hpp"

namespace pdlee {

namespace {

// One loop for all three compression laws; the law is a template parameter (no branch per bond
// beyond the compiled-in one).
template <Compression Law>
uint64_t bond_forces_impl(PdBody& b) {
  const size_t n = b.n;
  const double* __restrict ux = b.u[0].data();
  const double* __restrict uy = b.u[1].data();
  const double* __restrict uz = b.u[2].data();
  double* __restrict fx = b.f[0].data();
  double* __restrict fy = b.f[1].data();
  double* __restrict fz = b.f[2].data();
  const uint32_t* __restrict off = b.bond_offset.data();
  const uint32_t* __restrict bj = b.bond_j.data();
  uint16_t* __restrict code = b.bond_code.data();
  const float* __restrict scale = b.bond_scale.data();
  float* __restrict plastic = b.bond_plastic.data();
  const uint8_t* __restrict mat = b.material.data();
  const double* __restrict vol = b.volume.data();
  const StencilEntry* __restrict st = b.stencil.data();
  const BondParams* __restrict pairs = b.pair.data();
  const int nm = b.nmat;
  uint64_t broken = 0;
#pragma omp parallel for schedule(static, 256) reduction(+ : broken)
  for (size_t i = 0; i < n; ++i) {
    const double uxi = ux[i], uyi = uy[i], uzi = uz[i];
    const BondParams* __restrict row = pairs + mat[i] * nm;
    const double vi = vol[i];
    double ax = 0, ay = 0, az = 0, released = 0, dissipated = 0;
    for (uint32_t k = off[i]; k < off[i + 1]; ++k) {
      const uint16_t cd = code[k];
      if (cd & kBondBroken) continue;
      const uint32_t j = bj[k];
      const StencilEntry& e = st[cd];
      // Eq. 4 with the bond vector as reference vector + displacement difference (periodic-safe).
      const double dx = e.xi[0] + (ux[j] - uxi);
      const double dy = e.xi[1] + (uy[j] - uyi);
      const double dz = e.xi[2] + (uz[j] - uzi);
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double s = (r - e.r0) * e.inv_r0;
      const BondParams& p = row[mat[j]];
      const double w = static_cast<double>(scale[k]) * vi * vol[j];
      if (s > p.critical_stretch) {
        // Irreversible break; half the bond's energy is booked at each end.
        code[k] = cd | kBondBroken;
        double en;
        if constexpr (Law == Compression::Plastic) {
          const double el = s - plastic[k];
          en = 0.5 * p.c * el * el;
        } else {
          en = PmbBond::capped_energy(s, p);
        }
        released += 0.5 * en * e.r0 * w;
        ++broken;
        continue;
      }
      double sf;
      if constexpr (Law == Compression::Plastic) {
        double diss = 0;
        sf = PmbBond::plastic_stretch(s, plastic[k], p, diss);
        dissipated += 0.5 * diss * e.r0 * w;
      } else if constexpr (Law == Compression::Capped) {
        sf = PmbBond::capped_stretch(s, p);
      } else {
        sf = s;
      }
      // Eq. 2: f = c s n, times V_i V_j and the partial-volume/surface factor.
      const double fm = p.c * sf * w / r;
      ax += fm * dx;
      ay += fm * dy;
      az += fm * dz;
    }
    fx[i] += ax;
    fy[i] += ay;
    fz[i] += az;
    if (released != 0) b.released_energy[i] += released;
    if constexpr (Law == Compression::Plastic) b.plastic_work[i] += dissipated;
  }
  return broken;
}

}  // namespace

uint64_t bond_forces(PdBody& b, Compression law) {
  switch (law) {
    case Compression::Elastic: return bond_forces_impl<Compression::Elastic>(b);
    case Compression::Capped: return bond_forces_impl<Compression::Capped>(b);
    case Compression::Plastic: return bond_forces_impl<Compression::Plastic>(b);
  }
  return 0;
}

double kinetic_energy(const PdBody& b) {
  return deterministic_sum(b.n, [&](size_t i) {
    return 0.5 * b.mass[i] * (b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]);
  });
}

// Calls fn(i, k, j, s, r, dx, dy, dz) for every intact bond of i.
template <class F>
inline void for_intact_bonds(const PdBody& b, size_t i, F&& fn) {
  for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
    const uint16_t cd = b.bond_code[k];
    if (cd & kBondBroken) continue;
    const uint32_t j = b.bond_j[k];
    const StencilEntry& e = b.stencil[cd];
    const double dx = e.xi[0] + (b.u[0][j] - b.u[0][i]);
    const double dy = e.xi[1] + (b.u[1][j] - b.u[1][i]);
    const double dz = e.xi[2] + (b.u[2][j] - b.u[2][i]);
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    fn(k, j, e, (r - e.r0) * e.inv_r0, r, dx, dy, dz);
  }
}

double bond_energy(const PdBody& b, Compression law) {
  return deterministic_sum(b.n, [&](size_t i) {
    double en = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double, double, double, double) {
      const BondParams& p = row[b.material[j]];
      double w;
      if (law == Compression::Plastic) {
        const double el = s - b.bond_plastic[k];
        w = 0.5 * p.c * el * el;
      } else if (law == Compression::Capped) {
        w = PmbBond::capped_energy(s, p);
      } else {
        w = 0.5 * p.c * s * s;
      }
      en += 0.5 * w * e.r0 * b.bond_scale[k] * b.volume[i] * b.volume[j];
    });
    return en;
  });
}

void compute_damage(const PdBody& b, std::vector<double>& damage) {
  damage.assign(b.n, 0.0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    if (b.family_volume[i] == 0) { damage[i] = 1.0; continue; }
    double intact = 0;
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k)
      if (!(b.bond_code[k] & kBondBroken)) intact += b.volume[b.bond_j[k]];
    damage[i] = 1.0 - intact / b.family_volume[i];
  }
}

uint64_t broken_bond_count(const PdBody& b) {
  uint64_t c = 0;
#pragma omp parallel for reduction(+ : c)
  for (size_t k = 0; k < b.bond_code.size(); ++k) c += (b.bond_code[k] & kBondBroken) ? 1 : 0;
  return c;
}

void compute_stress(const PdBody& b, Compression law, std::vector<double>& s6, std::vector<double>& vm) {
  s6.assign(6 * b.n, 0.0);
  vm.assign(b.n, 0.0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    double t[6] = {0, 0, 0, 0, 0, 0};
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry&, double s, double r, double dx, double dy, double dz) {
      const BondParams& p = row[b.material[j]];
      double sf = s;
      if (law == Compression::Capped) sf = PmbBond::capped_stretch(s, p);
      if (law == Compression::Plastic) sf = s - b.bond_plastic[k];
      const double fm = p.c * sf * b.bond_scale[k] * b.volume[i] * b.volume[j] / r;
      const double f[3] = {fm * dx, fm * dy, fm * dz};
      t[0] += dx * f[0]; t[1] += dy * f[1]; t[2] += dz * f[2];
      t[3] += dx * f[1]; t[4] += dy * f[2]; t[5] += dx * f[2];
    });
    const double inv = 0.5 / b.volume[i];
    for (int c = 0; c < 6; ++c) s6[6 * i + c] = t[c] * inv;
    const double* q = &s6[6 * i];
    vm[i] = std::sqrt(0.5 * ((q[0] - q[1]) * (q[0] - q[1]) + (q[1] - q[2]) * (q[1] - q[2]) + (q[2] - q[0]) * (q[2] - q[0])) +
                      3.0 * (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]));
  }
}


double stable_time_step(const PdBody& b) {
  double dt = std::numeric_limits<double>::infinity();
#pragma omp parallel for reduction(min : dt)
  for (size_t i = 0; i < b.n; ++i) {
    double k = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for (uint32_t q = b.bond_offset[i]; q < b.bond_offset[i + 1]; ++q) {
      const uint32_t j = b.bond_j[q];
      const StencilEntry& e = b.stencil[b.bond_code[q] & ~kBondBroken];
      k += row[b.material[j]].c * b.bond_scale[q] * b.volume[i] * b.volume[j] * e.inv_r0;
    }
    if (k > 0) dt = std::min(dt, std::sqrt(2.0 * b.mass[i] / k));
  }
  return dt;
}

}  // namespace pdlee
