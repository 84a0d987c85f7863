#include "pdlee/pd/kernels.hpp"

#include <cmath>
#include <type_traits>

#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/bond_law.hpp"
#include "pdlee/pd/constants.hpp"

namespace pdlee {

namespace {

// Calls fn(k, j, e, s, r, dx, dy, dz) for every intact bond of i (Eq. 4; bond vector = stencil
// vector + displacement difference). The scalar passes and the observers share it.
template <class F>
inline void for_intact_bonds(const PdBody& b, size_t i, F&& fn) {
  for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
    const uint16_t cd = b.bond_code[k];
    if (cd & kBondBroken) continue;
    const uint32_t j = b.partner(i, k);
    const StencilEntry& e = b.stencil[cd];
    const double dx = e.xi[0] + (b.u[0][j] - b.u[0][i]);
    const double dy = e.xi[1] + (b.u[1][j] - b.u[1][i]);
    const double dz = e.xi[2] + (b.u[2][j] - b.u[2][i]);
    const double r = std::sqrt(length2(dx, dy, dz));  // (make_stencil's rounding: s = 0 at rest)
    fn(k, j, e, (r - e.r0) * e.inv_r0, r, dx, dy, dz);
  }
}

// Law constants with the lattice cell volume folded in: all particles of a lattice body have the
// same volume V, so V_i V_j = V^2 (kept in the table, not loaded per bond).
struct KernelParams {
  double cvv, critical_stretch, yield_stretch, c;
};

// Forces of the intact bonds k0..k1 of one particle, branch-free so that it vectorises (gathers);
// a separate function so that the compiler sees the restrict pointers (not OpenMP's shared block).
// Returns 1 if some intact bond exceeds its critical stretch (handled by the caller).
// Full: the row holds the whole stencil in order (interior particles), so the stencil tables are
// read contiguously instead of gathered.
template <class Law, bool Multi, bool PerBond, bool Full>
inline int intact_bonds_force(size_t k0, size_t k1, double uxi, double uyi, double uzi, const double* __restrict ux,
                              const double* __restrict uy, const double* __restrict uz, const uint32_t* __restrict bj,
                              const uint16_t* __restrict code, const float* __restrict scale,
                              const int32_t* __restrict mat, const double* __restrict pcvv,
                              const double* __restrict psc, const double* __restrict pys, const double* __restrict sx,
                              const double* __restrict sy, const double* __restrict sz, const double* __restrict sr0,
                              const double* __restrict sinv, const double* __restrict sfac, double& fx, double& fy,
                              double& fz) {
  double ax = 0, ay = 0, az = 0;
  int breaking = 0;
  // Single material: the law constants are loop invariants (loading them through the pointers
  // inside the loop stops GCC 12 from vectorising it).
  const double cvv0 = pcvv[0], sc0 = psc[0], ys0 = pys[0];
#pragma omp simd reduction(+ : ax, ay, az) reduction(| : breaking)
  for (size_t k = k0; k < k1; ++k) {
    const int cd = code[k];
    const size_t q = Full ? k - k0 : static_cast<size_t>(cd & ~kBondBroken);
    const uint32_t j = bj[k];
    // Eq. 4 with the bond vector as reference vector + displacement difference (periodic-safe).
    const double dx = sx[q] + (ux[j] - uxi);
    const double dy = sy[q] + (uy[j] - uyi);
    const double dz = sz[q] + (uz[j] - uzi);
    const double r = std::sqrt(length2(dx, dy, dz));
    const double s = (r - sr0[q]) * sinv[q];
    // material pair column (pcvv etc. point at particle i's row of the pair table)
    const double cvv = Multi ? pcvv[mat[j]] : cvv0;
    const double scrit = Multi ? psc[mat[j]] : sc0;
    const double w = PerBond ? static_cast<double>(scale[k]) : sfac[q];
    const bool intact = (cd & kBondBroken) == 0;
    const bool breaks = Law::breaks(s, scrit);
    breaking |= (intact & breaks);
    const double sf = Law::force_stretch(s, Law::uses_yield ? (Multi ? pys[mat[j]] : ys0) : 0.0);  // Eq. 6
    // Eq. 2: f = c s n, times V_i V_j and the partial-volume/surface factor.
    const double fm = (intact & !breaks) ? bond_force_magnitude(cvv, sf, w) / r : 0.0;
    ax += fm * dx;
    ay += fm * dy;
    az += fm * dz;
  }
  fx = ax;
  fy = ay;
  fz = az;
  return breaking;
}

// One loop for all compression laws and body kinds; the variants are template parameters, so no
// branch per bond beyond the compiled-in ones. Multi: more than one material (pair-table lookup
// per bond). PerBond: per-bond factors (surface correction) instead of the stencil's.
template <class Law, bool Multi, bool PerBond>
uint64_t bond_forces_impl(PdBody& b) {
  const size_t n = b.n;
  // This row kernel gathers the partners per bond: where the lattice gives them (PdBody::partner),
  // the reference use of it (tests, benchmarks) stores them once.
  if (b.bond_j.empty() && b.bonds() > 0) {
    std::vector<uint32_t> j(b.bonds());
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) j[k] = b.partner(i, k);
    b.bond_j = std::move(j);
  }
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
  if (Law::plastic_history && b.bond_plastic.empty()) b.bond_plastic.assign(b.bonds(), 0.0f);
  float* __restrict plastic = b.bond_plastic.data();
  const uint8_t* __restrict mat = b.material.data();
  const int32_t* __restrict mat32 = b.material32.data();
  const uint8_t* __restrict mixed_family = b.mixed_family.data();
  const int nm = b.nmat;
  const double V2 = b.volume[0] * b.volume[0];
  std::vector<KernelParams> table(b.pair.size());
  for (size_t q = 0; q < table.size(); ++q)
    table[q] = {b.pair[q].c * V2, b.pair[q].critical_stretch, b.pair[q].yield_stretch, b.pair[q].c};
  const KernelParams* __restrict pairs = table.data();
  std::vector<double> ptab(3 * table.size());
  for (size_t q = 0; q < table.size(); ++q) {
    ptab[q] = table[q].cvv;
    ptab[table.size() + q] = table[q].critical_stretch;
    ptab[2 * table.size() + q] = table[q].yield_stretch;
  }
  const double* pcvv = ptab.data();
  const double* psc = pcvv + table.size();
  const double* pys = psc + table.size();
  // The stencil as separate arrays, so that the vectorised loop gathers plain doubles.
  const size_t ns = b.stencil.size();
  const std::vector<double> soa = stencil_columns(b);
  const double* __restrict sx = soa.data();
  const double* __restrict sy = sx + ns;
  const double* __restrict sz = sy + ns;
  const double* __restrict sr0 = sz + ns;
  const double* __restrict sinv = sr0 + ns;
  const double* __restrict sfac = sinv + ns;
  uint64_t broken = 0;
#pragma omp parallel for schedule(static, 64) reduction(+ : broken)
  for (size_t i = 0; i < n; ++i) {
    const double uxi = ux[i], uyi = uy[i], uzi = uz[i];
    const KernelParams* __restrict row = pairs + (Multi ? mat[i] * nm : 0);
    double ax = 0, ay = 0, az = 0;
    const uint32_t k0 = off[i], k1 = off[i + 1];
    // Irreversible break, half the released energy booked at each end (the law's released_stretch).
    auto released_at_break = [&](const KernelParams& p, const StencilEntry& e, uint32_t k, double s) {
      const double w = PerBond ? static_cast<double>(scale[k]) : e.volume_factor;
      return half_released_energy(p.c, Law::released_stretch(s, p.critical_stretch), e.r0, w, V2);
    };
    if constexpr (!Law::plastic_history) {
      // Branch-free pass (vectorises with gathers): broken or breaking bonds contribute nothing;
      // bonds that break now are handled in the scalar pass below, which is rare.
      const size_t ro = Multi ? size_t(mat[i]) * nm : 0;
      // A particle whose whole family is of its own material (away from interfaces) uses the
      // single-material loop with hoisted constants: no per-bond pair-table gathers.
      const bool mixed = Multi && mixed_family[i];
      const size_t own = Multi ? ro + mat[i] : 0;
      auto run = [&](auto multi, auto full) {
        constexpr bool M = decltype(multi)::value, F = decltype(full)::value;
        const size_t o = M ? ro : own;
        return intact_bonds_force<Law, M, PerBond, F>(k0, k1, uxi, uyi, uzi, ux, uy, uz, bj, code, scale, mat32,
                                                      pcvv + o, psc + o, pys + o, sx, sy, sz, sr0, sinv, sfac, ax, ay,
                                                      az);
      };
      using T = std::true_type;
      using Fa = std::false_type;
      const bool full = k1 - k0 == ns;
      const int breaking = mixed ? (full ? run(T{}, T{}) : run(T{}, Fa{})) : (full ? run(Fa{}, T{}) : run(Fa{}, Fa{}));
      if (breaking) {
        double released = 0;
        for_intact_bonds(b, i,
                         [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double, double, double, double) {
                           const KernelParams& p = Multi ? row[mat[j]] : row[0];
                           if (!Law::breaks(s, p.critical_stretch)) return;
                           code[k] |= kBondBroken;
                           released += released_at_break(p, e, k, s);
                           ++broken;
                         });
        b.released_energy[i] += released;
      }
    } else {
      double released = 0, dissipated = 0;
      for_intact_bonds(
          b, i,
          [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
            const KernelParams& p = Multi ? row[mat[j]] : row[0];
            const double w = PerBond ? static_cast<double>(scale[k]) : e.volume_factor;
            if (Law::breaks(s - plastic[k], p.critical_stretch)) {
              code[k] |= kBondBroken;
              released += released_at_break(p, e, k, s - plastic[k]);
              plastic[k] = 0;  // (a broken bond has no set; the tiles' rule too)
              ++broken;
              return;
            }
            const auto y = Law::yield(s, static_cast<double>(plastic[k]), p.yield_stretch);  // Eq. 6 with a set
            plastic[k] = static_cast<float>(y.sp);  // (exact: y.sp is a float value)
            dissipated += half_bond_energy(p.cvv, w, y.work, e.r0);
            const double fm = bond_force_magnitude(p.cvv, Law::force_stretch(y.elastic, p.yield_stretch), w) / r;
            ax += fm * dx;
            ay += fm * dy;
            az += fm * dz;
          });
      b.released_energy[i] += released;
      b.plastic_work[i] += dissipated;
    }
    fx[i] += ax;
    fy[i] += ay;
    fz[i] += az;
  }
  return broken;
}

template <class Law>
uint64_t dispatch(PdBody& b) {
  const bool multi = b.nmat > 1;
  if (b.per_bond_scale) return multi ? bond_forces_impl<Law, true, true>(b) : bond_forces_impl<Law, false, true>(b);
  return multi ? bond_forces_impl<Law, true, false>(b) : bond_forces_impl<Law, false, false>(b);
}

}  // namespace

std::vector<double> stencil_columns(const PdBody& b, size_t extra) {
  std::vector<double> soa;
  stencil_columns(b, extra, soa);
  return soa;
}

void stencil_columns(const PdBody& b, size_t extra, std::vector<double>& soa) {
  const size_t ns = b.stencil.size();
  soa.assign((6 + extra) * ns, 0.0);
  for (size_t q = 0; q < ns; ++q) {
    const auto& e = b.stencil[q];
    soa[q] = e.xi[0];
    soa[ns + q] = e.xi[1];
    soa[2 * ns + q] = e.xi[2];
    soa[3 * ns + q] = e.r0;
    soa[4 * ns + q] = e.inv_r0;
    soa[5 * ns + q] = e.volume_factor;
  }
}

uint64_t bond_forces_lammps_directed(PdBody& b, bool update_s0) {
  const double V2 = b.volume[0] * b.volume[0];
  uint64_t broken = 0;
#pragma omp parallel for schedule(static, 64) reduction(+ : broken)
  for (size_t i = 0; i < b.n; ++i) {
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    double ax = 0, ay = 0, az = 0, released = 0, smin = std::numeric_limits<double>::infinity();
    bool any = false;
    for_intact_bonds(
        b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
          const double w = b.bond_factor(k), c = row[b.material[j]].c;
          const double fm =
              bond_force_magnitude(c * V2, LammpsBond::force_stretch(s, 0.0), w) / r;  // Eq. 2, acting first
          ax += fm * dx;
          ay += fm * dy;
          az += fm * dz;
          any = true;
          smin = std::min(smin, s);
          if (LammpsBond::breaks(s, b.s0[i], b.s0[j])) {
            b.bond_code[k] |= kBondBroken;
            released += half_released_energy(c, LammpsBond::released_stretch(s, 0.0), e.r0, w, V2);
            ++broken;
          }
        });
    b.f[0][i] += ax;
    b.f[1][i] += ay;
    b.f[2][i] += az;
    b.released_energy[i] += released;
    const double s00 = row[b.material[i]].critical_stretch;
    b.s0_next[i] =
        any ? LammpsBond::next_s0(s00, b.alpha[b.material[i]], smin) : std::numeric_limits<double>::infinity();
  }
  if (update_s0) std::swap(b.s0, b.s0_next);
  std::fill(b.s0_next.begin(), b.s0_next.end(),
            std::numeric_limits<double>::infinity());  // (as the tiled kernel leaves it)
  return broken;
}

uint64_t bond_forces_directed(PdBody& b, Compression law) {
  if (b.tiles.holds_plastic()) b.invalidate_tiles();  // (the set back into the rows, which this kernel updates)
  return with_bond_law(law, [&](auto l) { return dispatch<decltype(l)>(b); });
}

double kinetic_energy(const PdBody& b) {
  return deterministic_sum(b.n, [&](size_t i) {
    return 0.5 * b.mass[i] * (b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]);
  });
}

// The plastic set of each directed bond as the row observers read it: null (no set) for the laws
// without one or rows never allocated, else the rows or, where the tiles hold it, a copy in `keep`.
template <class Law>
const float* row_plastic_set(const PdBody& b, std::vector<float>& keep) {
  if constexpr (!Law::plastic_history) return nullptr;
  if (b.tiles.holds_plastic()) return (keep = plastic_set(b)).data();
  return b.bond_plastic.empty() ? nullptr : b.bond_plastic.data();
}

// The stretch bond k acts with: its elastic part s - s_p where the law keeps a set (sp: row_plastic_set).
inline double acting_stretch(const float* sp, uint32_t k, double s) { return sp ? s - sp[k] : s; }

// Energy of i's half of each of its intact bonds under the law.
template <class Law>
double particle_bond_energy(const PdBody& b, const float* sp, size_t i) {
  double en = 0;
  const BondParams* row = &b.pair[b.material[i] * b.nmat];
  for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double, double, double, double) {
    const BondParams& p = row[b.material[j]];
    const double g = Law::energy(acting_stretch(sp, k, s), p.yield_stretch);
    en += half_bond_energy(p.c * b.volume[i] * b.volume[j], b.bond_factor(k), g, e.r0);
  });
  return en;
}

double particle_damage(const PdBody& b, size_t i) {
  if (b.family_volume[i] == 0) return 0.0;  // never had bonds: nothing to lose (Eq. 7 is 0/0)
  double intact = 0;
  for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k)
    if (!(b.bond_code[k] & kBondBroken)) intact += b.volume[b.partner(i, k)];
  return 1.0 - intact / b.family_volume[i];
}

double bond_energy(const PdBody& b, Compression law) {
  return with_bond_law(law, [&](auto l) {
    using Law = decltype(l);
    // (where the tiles hold the set: their pass, not a copy of it per directed bond)
    if (Law::plastic_history && b.tiles.holds_plastic()) {
      std::vector<double> d, s6, vm;
      return observe_bonds(b, law, d, s6, vm);
    }
    std::vector<float> keep;
    const float* sp = row_plastic_set<Law>(b, keep);
    return deterministic_sum(b.n, [&](size_t i) { return particle_bond_energy<Law>(b, sp, i); });
  });
}

void compute_damage(const PdBody& b, std::vector<double>& damage) {
  damage.assign(b.n, 0.0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) damage[i] = particle_damage(b, i);
}

namespace {

template <class Law>
double observe_directed(const PdBody& b, std::vector<double>& damage, std::vector<double>& s6,
                        std::vector<double>& vm) {
  damage.resize(b.n);
  s6.assign(6 * b.n, 0.0);
  vm.assign(b.n, 0.0);
  std::vector<double> energy(b.n);
  std::vector<float> keep;
  const float* sp = row_plastic_set<Law>(b, keep);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    double t[6] = {0, 0, 0, 0, 0, 0}, en = 0, intact = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for_intact_bonds(
        b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
          const BondParams& p = row[b.material[j]];
          const double cvv = p.c * b.volume[i] * b.volume[j], w = b.bond_factor(k), sa = acting_stretch(sp, k, s);
          intact += b.volume[j];
          en += half_bond_energy(cvv, w, Law::energy(sa, p.yield_stretch), e.r0);
          const double fm = bond_force_magnitude(cvv, Law::force_stretch(sa, p.yield_stretch), w) / r;
          const double f[3] = {fm * dx, fm * dy, fm * dz};
          t[0] += dx * f[0];
          t[1] += dy * f[1];
          t[2] += dz * f[2];
          t[3] += dx * f[1];
          t[4] += dy * f[2];
          t[5] += dx * f[2];
        });
    damage[i] = b.family_volume[i] == 0 ? 0.0 : 1.0 - intact / b.family_volume[i];  // Eq. 7; never bonded: 0
    energy[i] = en;
    // virial stress sigma_i = 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij
    const double inv = 0.5 / b.volume[i];
    double q[6];
    for (size_t c = 0; c < 6; ++c) q[c] = s6[c * b.n + i] = t[c] * inv;
    vm[i] = von_mises(q);
  }
  return deterministic_sum(b.n, [&](size_t i) { return energy[i]; });
}

}  // namespace

double observe_bonds_directed(const PdBody& b, Compression law, std::vector<double>& damage, std::vector<double>& s6,
                              std::vector<double>& vm) {
  return with_bond_law(law, [&](auto l) { return observe_directed<decltype(l)>(b, damage, s6, vm); });
}

double stable_time_step(const PdBody& b) {
  double dt = std::numeric_limits<double>::infinity();
#pragma omp parallel for reduction(min : dt)
  for (size_t i = 0; i < b.n; ++i) {
    double k = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for (uint32_t q = b.bond_offset[i]; q < b.bond_offset[i + 1]; ++q) {
      const uint32_t j = b.partner(i, q);
      const StencilEntry& e = b.stencil[b.bond_code[q] & ~kBondBroken];
      k += row[b.material[j]].c * b.bond_factor(q) * b.volume[i] * b.volume[j] * e.inv_r0;
    }
    // The short-range repulsion is a spring too: a particle pressed by its 6 nearest neighbours
    // has stiffness 6 k_c. On a bonded lattice the bonds are stiffer (the bond sum rules); for
    // particles without bonds this is the only limit.
    const double kc = 6.0 * row[b.material[i]].contact_k * b.volume[i] * b.volume[i];
    k = std::max(k, kc);
    if (k > 0) dt = std::min(dt, std::sqrt(2.0 * b.mass[i] / k));
  }
  return dt;
}

}  // namespace pdlee
