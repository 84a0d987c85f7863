#include "pdlee/pd/kernels.hpp"

#include <cmath>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <type_traits>

#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/pmb_bond.hpp"

namespace pdlee {

namespace {

// Calls fn(k, j, e, s, r, dx, dy, dz) for every intact bond of i (Eq. 4; bond vector = stencil
// vector + displacement difference). The scalar passes and the observers share it.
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
template <Compression Law, bool Multi, bool PerBond, bool Full>
inline int intact_bonds_force(size_t k0, size_t k1, double uxi, double uyi, double uzi, const double* __restrict ux,
                              const double* __restrict uy, const double* __restrict uz, const uint32_t* __restrict bj,
                              const uint16_t* __restrict code, const float* __restrict scale, const int32_t* __restrict mat,
                              const double* __restrict pcvv, const double* __restrict psc, const double* __restrict pys,
                              const double* __restrict sx, const double* __restrict sy,
                              const double* __restrict sz, const double* __restrict sr0, const double* __restrict sinv,
                              const double* __restrict sfac, double& fx, double& fy, double& fz) {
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
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double s = (r - sr0[q]) * sinv[q];
    // material pair column (pcvv etc. point at particle i's row of the pair table)
    const double cvv = Multi ? pcvv[mat[j]] : cvv0;
    const double scrit = Multi ? psc[mat[j]] : sc0;
    const double w = PerBond ? static_cast<double>(scale[k]) : sfac[q];
    const bool intact = (cd & kBondBroken) == 0;
    const bool breaks = s > scrit;
    breaking |= (intact & breaks);
    double sf = s;
    if constexpr (Law == Compression::Capped) sf = std::max(s, Multi ? pys[mat[j]] : ys0);  // Eq. 6
    // Eq. 2: f = c s n, times V_i V_j and the partial-volume/surface factor.
    const double fm = (intact & !breaks) ? cvv * sf * w / r : 0.0;
    ax += fm * dx;
    ay += fm * dy;
    az += fm * dz;
  }
  fx = ax;
  fy = ay;
  fz = az;
  return breaking;
}

constexpr uint32_t kTileBit = 0x80000000u;

// The work items of PdBody::work: tiles greedily along each x-run, single particles elsewhere.
void prepare_work(PdBody& b) {
  const size_t n = b.n;
  // shifted[i]: i's row has the same stencil offsets as (i-1)'s, each partner shifted by one index
  // (true along a run of the fast lattice axis, surface particles included, except where the shape
  // changes along the run)
  std::vector<uint8_t> shifted(n, 0);
#pragma omp parallel for schedule(static)
  for (size_t i = 1; i < n; ++i) {
    const uint32_t a = b.bond_offset[i - 1], c = b.bond_offset[i], len = b.bond_offset[i + 1] - c;
    if (len != c - a || b.material[i] != b.material[i - 1]) continue;
    bool ok = true;
    for (uint32_t k = 0; k < len && ok; ++k)
      ok = b.bond_j[c + k] == b.bond_j[a + k] + 1 && (b.bond_code[c + k] & ~kBondBroken) == (b.bond_code[a + k] & ~kBondBroken);
    shifted[i] = ok;
  }
  b.work.clear();
  for (size_t i = 0; i < n;) {
    bool tile = i + kTile <= n;
    for (size_t t = 1; t < kTile && tile; ++t) tile = shifted[i + t];
    b.work.push_back(static_cast<uint32_t>(i) | (tile ? kTileBit : 0u));
    i += tile ? kTile : 1;
  }
}

#if defined(__AVX512F__)
// 1/sqrt(d2) to about 1 ulp: the 14-bit hardware estimate and two Newton steps (a square root and a
// division cost several times more on this hardware; Eq. 2 needs 1/r and Eq. 4 r = d2/r).
inline __m512d inv_sqrt(__m512d d2) {
  const __m512d half = _mm512_set1_pd(0.5), three_halves = _mm512_set1_pd(1.5);
  __m512d y = _mm512_mask_rsqrt14_pd(_mm512_setzero_pd(), 0xFF, d2);  // (the unmasked form trips GCC 12 -Wmaybe-uninitialized)
  const __m512d hd2 = _mm512_mul_pd(half, d2);
  y = _mm512_mul_pd(y, _mm512_fnmadd_pd(hd2, _mm512_mul_pd(y, y), three_halves));
  return _mm512_mul_pd(y, _mm512_fnmadd_pd(hd2, _mm512_mul_pd(y, y), three_halves));
}

// The eight bonds of one stencil offset of a tile: bond vectors (Eq. 4: reference vector +
// displacement difference, the partners' displacements loaded contiguously from j0), 1/r, stretch.
struct TileBond {
  __m512d dx, dy, dz, y, s;
};
inline TileBond tile_bond(const double* __restrict ux, const double* __restrict uy, const double* __restrict uz, uint32_t j0, __m512d vxi,
                          __m512d vyi, __m512d vzi, double ex, double ey, double ez, double r0, double inv) {
  TileBond t;
  t.dx = _mm512_add_pd(_mm512_set1_pd(ex), _mm512_sub_pd(_mm512_loadu_pd(ux + j0), vxi));
  t.dy = _mm512_add_pd(_mm512_set1_pd(ey), _mm512_sub_pd(_mm512_loadu_pd(uy + j0), vyi));
  t.dz = _mm512_add_pd(_mm512_set1_pd(ez), _mm512_sub_pd(_mm512_loadu_pd(uz + j0), vzi));
  const __m512d d2 = _mm512_fmadd_pd(t.dz, t.dz, _mm512_fmadd_pd(t.dy, t.dy, _mm512_mul_pd(t.dx, t.dx)));
  t.y = inv_sqrt(d2);
  t.s = _mm512_mul_pd(_mm512_sub_pd(_mm512_mul_pd(d2, t.y), _mm512_set1_pd(r0)), _mm512_set1_pd(inv));
  return t;
}

#endif

// Adds a tile's forces to the particles not flagged in `breaking` (the caller recomputes those on
// the general path, which breaks their bonds) and returns `breaking`.
inline unsigned add_tile_forces(size_t i0, const double* ax, const double* ay, const double* az, unsigned breaking, double* __restrict fx,
                                double* __restrict fy, double* __restrict fz) {
  for (size_t t = 0; t < kTile; ++t) {
    if ((breaking >> t) & 1u) continue;
    fx[i0 + t] += ax[t];
    fy[i0 + t] += ay[t];
    fz[i0 + t] += az[t];
  }
  return breaking;
}

// Forces of kTile consecutive particles i0.. of a tile with no broken bond: their rows have the same
// stencil offsets (row0/cq: the first particle's partners and codes), and for each offset the kTile
// neighbours are consecutive, so they are loaded contiguously and the kTile bonds vectorise
// across particles (no gathers). Each particle sums its bonds in stencil order. Returns a bit mask of
// the particles with a bond past its critical stretch (left out here, broken by the caller).
// The tile's particles share one material; pcvv/psc/pys point at its row of the pair table. Multi:
// some bond partner is of another material (near an interface), so the law constants are looked up
// per bond (contiguous material loads, gathers from the small table); otherwise they are constants.
template <Compression Law, bool Multi>
inline unsigned tile_force(size_t i0, const uint32_t* __restrict row0, const uint16_t* __restrict cq, size_t len, const double* __restrict ux,
                           const double* __restrict uy,
                           const double* __restrict uz, const int32_t* __restrict mat, const double* __restrict sx,
                           const double* __restrict sy, const double* __restrict sz, const double* __restrict sr0,
                           const double* __restrict sinv, const double* __restrict sfac, const double* __restrict pcvv,
                           const double* __restrict psc, const double* __restrict pys, size_t own, double* __restrict fx,
                           double* __restrict fy, double* __restrict fz) {
  const double cvv = pcvv[own], sc = psc[own], ys = pys[own];
#if defined(__AVX512F__)
  static_assert(kTile == 8, "one AVX-512 vector of doubles per tile");
  const __m512d vxi = _mm512_loadu_pd(ux + i0), vyi = _mm512_loadu_pd(uy + i0), vzi = _mm512_loadu_pd(uz + i0);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d vsc = _mm512_set1_pd(sc), vys = _mm512_set1_pd(ys), vcvv = _mm512_set1_pd(cvv);
  __m512d vax = zero, vay = zero, vaz = zero;
  __mmask8 vbrk = 0;
  for (size_t k = 0; k < len; ++k) {
    const size_t q = cq[k] & ~kBondBroken;
    const uint32_t j0 = row0[k];
    const TileBond tb = tile_bond(ux, uy, uz, j0, vxi, vyi, vzi, sx[q], sy[q], sz[q], sr0[q], sinv[q]);
    const __m512d dx = tb.dx, dy = tb.dy, dz = tb.dz, y = tb.y, s = tb.s;
    __m512d qcvv = vcvv, qsc = vsc, qys = vys;
    if constexpr (Multi) {
      // the eight partners are mostly of one material (layers are slabs): then broadcast its
      // constants; gathers from the table only where a material boundary crosses the run
      const __m256i mj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mat + j0));
      const int m0 = mat[j0];
      if (_mm256_cmpeq_epi32_mask(mj, _mm256_set1_epi32(m0)) == 0xFF) {
        qcvv = _mm512_set1_pd(pcvv[m0]);
        qsc = _mm512_set1_pd(psc[m0]);
        qys = _mm512_set1_pd(pys[m0]);
      } else {
        qcvv = _mm512_i32gather_pd(mj, pcvv, 8);
        qsc = _mm512_i32gather_pd(mj, psc, 8);
        qys = _mm512_i32gather_pd(mj, pys, 8);
      }
    }
    const __mmask8 breaks = _mm512_cmp_pd_mask(s, qsc, _CMP_GT_OQ);
    vbrk |= breaks;
    const __m512d sf = Law == Compression::Capped ? _mm512_mask_max_pd(zero, 0xFF, s, qys) : s;  // Eq. 6
    // Eq. 2: f = c s (xi + eta) / r, times V^2 and the volume factor; none for a bond that breaks now
    const __m512d fm = _mm512_maskz_mul_pd(static_cast<__mmask8>(~breaks), _mm512_mul_pd(qcvv, _mm512_mul_pd(sf, _mm512_set1_pd(sfac[q]))), y);
    vax = _mm512_fmadd_pd(fm, dx, vax);
    vay = _mm512_fmadd_pd(fm, dy, vay);
    vaz = _mm512_fmadd_pd(fm, dz, vaz);
  }
  double ax[kTile], ay[kTile], az[kTile];
  _mm512_storeu_pd(ax, vax);
  _mm512_storeu_pd(ay, vay);
  _mm512_storeu_pd(az, vaz);
  return add_tile_forces(i0, ax, ay, az, vbrk, fx, fy, fz);
#else
  double xi[kTile], yi[kTile], zi[kTile], ax[kTile] = {}, ay[kTile] = {}, az[kTile] = {};
  int brk[kTile] = {};
  for (size_t t = 0; t < kTile; ++t) { xi[t] = ux[i0 + t]; yi[t] = uy[i0 + t]; zi[t] = uz[i0 + t]; }
  for (size_t k = 0; k < len; ++k) {
    const size_t q = cq[k] & ~kBondBroken;
    const double* __restrict xj = ux + row0[k];
    const double* __restrict yj = uy + row0[k];
    const double* __restrict zj = uz + row0[k];
    const double ex = sx[q], ey = sy[q], ez = sz[q], r0 = sr0[q], inv = sinv[q], w = sfac[q];
#pragma omp simd
    for (size_t t = 0; t < kTile; ++t) {
      const double dx = ex + (xj[t] - xi[t]), dy = ey + (yj[t] - yi[t]), dz = ez + (zj[t] - zi[t]);  // Eq. 4
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double s = (r - r0) * inv;
      const size_t mj = Multi ? static_cast<size_t>(mat[row0[k] + t]) : own;
      const bool breaks = s > (Multi ? psc[mj] : sc);
      double sf = s;
      if constexpr (Law == Compression::Capped) sf = std::max(s, Multi ? pys[mj] : ys);  // Eq. 6
      const double fm = breaks ? 0.0 : (Multi ? pcvv[mj] : cvv) * sf * w / r;          // Eq. 2
      ax[t] += fm * dx;
      ay[t] += fm * dy;
      az[t] += fm * dz;
      brk[t] |= breaks;
    }
  }
  unsigned mask = 0;
  for (size_t t = 0; t < kTile; ++t) mask |= unsigned(brk[t] != 0) << t;
  return add_tile_forces(i0, ax, ay, az, mask, fx, fy, fz);
#endif
}


// One loop for all compression laws and body kinds; the variants are template parameters, so no
// branch per bond beyond the compiled-in ones. Multi: more than one material (pair-table lookup
// per bond). PerBond: per-bond factors (surface correction) instead of the stencil's.
template <Compression Law, bool Multi, bool PerBond>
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
  std::vector<double> soa(6 * ns);
  for (size_t q = 0; q < ns; ++q) {
    const auto& e = b.stencil[q];
    soa[q] = e.xi[0]; soa[ns + q] = e.xi[1]; soa[2 * ns + q] = e.xi[2];
    soa[3 * ns + q] = e.r0; soa[4 * ns + q] = e.inv_r0; soa[5 * ns + q] = e.volume_factor;
  }
  const double* __restrict sx = soa.data();
  const double* __restrict sy = sx + ns;
  const double* __restrict sz = sy + ns;
  const double* __restrict sr0 = sz + ns;
  const double* __restrict sinv = sr0 + ns;
  const double* __restrict sfac = sinv + ns;
  uint64_t broken = 0;
  constexpr bool kTiled = Law != Compression::Plastic && !PerBond;
  if (b.work.empty() && n > 0) prepare_work(b);
  const uint32_t* __restrict work = b.work.data();
  // The work items are fixed by the lattice, so which particle takes which path does not depend on
  // the number of threads.
  const size_t nwork = b.work.size();
#pragma omp parallel for schedule(static, 64) reduction(+ : broken)
  for (size_t item = 0; item < nwork; ++item) {
  const bool is_tile = (work[item] & kTileBit) != 0;
  const size_t i_begin = work[item] & ~kTileBit, i_end = i_begin + (is_tile ? kTile : 1);
  unsigned tiled_breaking = 0;
  bool tiled = false;
  if constexpr (kTiled) {
    if (is_tile) {
      // all bonds of the tile intact? (the common case away from damage)
      uint16_t any = 0;
      const uint16_t* cd = code + off[i_begin];
      const size_t len = off[i_end] - off[i_begin];
#pragma omp simd reduction(| : any)
      for (size_t k = 0; k < len; ++k) any |= cd[k];
      if (!(any & kBondBroken)) {
        const size_t ro = Multi ? size_t(mat[i_begin]) * nm : 0, own = Multi ? mat[i_begin] : 0;
        bool mixed = false;
        if constexpr (Multi)
          for (size_t i = i_begin; i < i_end; ++i) mixed = mixed || mixed_family[i];
        tiled_breaking = mixed ? tile_force<Law, true>(i_begin, bj + off[i_begin], code + off[i_begin], off[i_begin + 1] - off[i_begin], ux, uy, uz, mat32, sx, sy, sz, sr0, sinv, sfac,
                                                       pcvv + ro, psc + ro, pys + ro, own, fx, fy, fz)
                               : tile_force<Law, false>(i_begin, bj + off[i_begin], code + off[i_begin], off[i_begin + 1] - off[i_begin], ux, uy, uz, mat32, sx, sy, sz, sr0, sinv, sfac,
                                                        pcvv + ro, psc + ro, pys + ro, own, fx, fy, fz);
        tiled = true;
      }
    }
  }
  for (size_t i = i_begin; i < i_end; ++i) {
    if (tiled && !((tiled_breaking >> (i - i_begin)) & 1u)) continue;
    const double uxi = ux[i], uyi = uy[i], uzi = uz[i];
    const KernelParams* __restrict row = pairs + (Multi ? mat[i] * nm : 0);
    double ax = 0, ay = 0, az = 0;
    const uint32_t k0 = off[i], k1 = off[i + 1];
    // Irreversible break: the bond releases the energy it held at the critical stretch, 1/2 c s_c^2
    // (what Eq. 5 calibrates against G_c), half booked at each end. A step can carry s past s_c;
    // the bond never exerted the force of that overshoot, so it is not booked.
    auto released_at_break = [&](const KernelParams& p, const StencilEntry& e, uint32_t k) {
      const double w = PerBond ? static_cast<double>(scale[k]) : e.volume_factor;
      return 0.25 * p.c * p.critical_stretch * p.critical_stretch * e.r0 * w * V2;
    };
    if constexpr (Law != Compression::Plastic) {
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
        return intact_bonds_force<Law, M, PerBond, F>(k0, k1, uxi, uyi, uzi, ux, uy, uz, bj, code, scale, mat32, pcvv + o,
                                                      psc + o, pys + o, sx, sy, sz, sr0, sinv, sfac, ax, ay, az);
      };
      using T = std::true_type;
      using Fa = std::false_type;
      const bool full = k1 - k0 == ns;
      const int breaking = mixed ? (full ? run(T{}, T{}) : run(T{}, Fa{})) : (full ? run(Fa{}, T{}) : run(Fa{}, Fa{}));
      if (breaking) {
        double released = 0;
        for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double, double, double, double) {
          const KernelParams& p = Multi ? row[mat[j]] : row[0];
          if (!(s > p.critical_stretch)) return;
          code[k] |= kBondBroken;
          released += released_at_break(p, e, k);
          ++broken;
        });
        b.released_energy[i] += released;
      }
    } else {
      double released = 0, dissipated = 0;
      for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
        const KernelParams& p = Multi ? row[mat[j]] : row[0];
        const double w = PerBond ? static_cast<double>(scale[k]) : e.volume_factor;
        if (s - plastic[k] > p.critical_stretch) {
          // The bond fails on its elastic stretch: a plastic set does not make it stronger.
          code[k] |= kBondBroken;
          released += released_at_break(p, e, k);
          ++broken;
          return;
        }
        double diss = 0;
        const BondParams bp{p.c, p.critical_stretch, p.yield_stretch, 0};
        const double sf = PmbBond::plastic_stretch(s, plastic[k], bp, diss);  // elastic part, Eq. 6 with a set
        dissipated += 0.5 * diss * e.r0 * w * V2;
        const double fm = p.cvv * sf * w / r;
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
  }
  return broken;
}

template <Compression Law>
uint64_t dispatch(PdBody& b) {
  const bool multi = b.nmat > 1;
  if (b.per_bond_scale) return multi ? bond_forces_impl<Law, true, true>(b) : bond_forces_impl<Law, false, true>(b);
  return multi ? bond_forces_impl<Law, true, false>(b) : bond_forces_impl<Law, false, false>(b);
}

}  // namespace

namespace {

#if defined(__AVX512F__)
// The LAMMPS rule on a tile (see tile_force): every intact bond acts; the tile's minimum stretch per
// particle gives s0_next. A particle with a bond that may break (s within 1e-12 of the threshold
// min(s0_i, s0_j) or above) is flagged and redone by the caller on the exact scalar path, so that
// both copies of a bond always decide with the same stretch. Single material.
unsigned tile_force_lammps(size_t i0, const uint32_t* __restrict row0, const uint16_t* __restrict cq, size_t len, const PdBody& b,
                           const double* __restrict sx, const double* __restrict sy, const double* __restrict sz,
                           const double* __restrict sr0, const double* __restrict sinv, double cvv, const double* __restrict sfac,
                           double* __restrict smin_out, double* __restrict fx, double* __restrict fy, double* __restrict fz) {
  const double *ux = b.u[0].data(), *uy = b.u[1].data(), *uz = b.u[2].data(), *s0 = b.s0.data();
  const __m512d vxi = _mm512_loadu_pd(ux + i0), vyi = _mm512_loadu_pd(uy + i0), vzi = _mm512_loadu_pd(uz + i0);
  const __m512d s0i = _mm512_loadu_pd(s0 + i0), vcvv = _mm512_set1_pd(cvv), margin = _mm512_set1_pd(1e-12);
  __m512d ax = _mm512_setzero_pd(), ay = ax, az = ax, smin = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  __mmask8 maybe = 0;
  for (size_t k = 0; k < len; ++k) {
    const size_t q = cq[k] & ~kBondBroken;
    const uint32_t j0 = row0[k];
    const TileBond tb = tile_bond(ux, uy, uz, j0, vxi, vyi, vzi, sx[q], sy[q], sz[q], sr0[q], sinv[q]);
    const __m512d dx = tb.dx, dy = tb.dy, dz = tb.dz, y = tb.y, s = tb.s;
    smin = _mm512_min_pd(smin, s);
    const __m512d fm = _mm512_mul_pd(_mm512_mul_pd(vcvv, _mm512_mul_pd(s, _mm512_set1_pd(sfac[q]))), y);  // Eq. 2
    ax = _mm512_fmadd_pd(fm, dx, ax);
    ay = _mm512_fmadd_pd(fm, dy, ay);
    az = _mm512_fmadd_pd(fm, dz, az);
    const __m512d thr = _mm512_min_pd(s0i, _mm512_loadu_pd(s0 + j0));
    maybe |= _mm512_cmp_pd_mask(_mm512_add_pd(s, _mm512_mul_pd(margin, _mm512_abs_pd(thr))), thr, _CMP_GT_OQ);
  }
  double tx[8], ty[8], tz[8], tm[8];
  _mm512_storeu_pd(tx, ax);
  _mm512_storeu_pd(ty, ay);
  _mm512_storeu_pd(tz, az);
  _mm512_storeu_pd(tm, smin);
  const unsigned flagged = maybe;
  for (size_t t = 0; t < 8; ++t) {
    if ((flagged >> t) & 1u) continue;
    fx[i0 + t] += tx[t];
    fy[i0 + t] += ty[t];
    fz[i0 + t] += tz[t];
    smin_out[t] = tm[t];
  }
  return flagged;
}
#endif

}  // namespace

uint64_t bond_forces_lammps(PdBody& b, bool update_s0) {
  const double V2 = b.volume[0] * b.volume[0];
  uint64_t broken = 0;
  if (b.work.empty() && b.n > 0) prepare_work(b);
  const size_t nwork = b.work.size(), ns = b.stencil.size();
  std::vector<double> soa(6 * ns);
  for (size_t q = 0; q < ns; ++q) {
    const auto& e = b.stencil[q];
    soa[q] = e.xi[0]; soa[ns + q] = e.xi[1]; soa[2 * ns + q] = e.xi[2]; soa[3 * ns + q] = e.r0; soa[4 * ns + q] = e.inv_r0;
    soa[5 * ns + q] = e.volume_factor;
  }
  // The tiles need one material, the stencil's volume factors (no surface correction) and an s0 for
  // every particle (not during LAMMPS's set-up call).
  [[maybe_unused]] const bool tiles = b.nmat == 1 && update_s0 && !b.per_bond_scale;  // (the tiled rule needs AVX-512)
#pragma omp parallel for schedule(static, 64) reduction(+ : broken)
  for (size_t item = 0; item < nwork; ++item) {
  const bool is_tile = (b.work[item] & kTileBit) != 0;
  const size_t i_begin = b.work[item] & ~kTileBit, i_end = i_begin + (is_tile ? kTile : 1);
  unsigned redo = ~0u;  // particles for the scalar path below
#if defined(__AVX512F__)
  if (tiles && is_tile && b.bond_offset[i_begin + 1] > b.bond_offset[i_begin]) {
    uint16_t anyb = 0;
    for (uint32_t k = b.bond_offset[i_begin]; k < b.bond_offset[i_end]; ++k) anyb |= b.bond_code[k];
    if (!(anyb & kBondBroken)) {
      double smin[kTile];
      const uint32_t o = b.bond_offset[i_begin];
      redo = tile_force_lammps(i_begin, b.bond_j.data() + o, b.bond_code.data() + o, b.bond_offset[i_begin + 1] - o, b, soa.data(),
                               soa.data() + ns, soa.data() + 2 * ns, soa.data() + 3 * ns, soa.data() + 4 * ns, b.pair[0].c * V2,
                               soa.data() + 5 * ns, smin, b.f[0].data(), b.f[1].data(), b.f[2].data());
      for (size_t t = 0; t < kTile; ++t)
        if (!((redo >> t) & 1u)) b.s0_next[i_begin + t] = b.pair[0].critical_stretch - b.alpha[0] * smin[t];
    }
  }
#endif
  for (size_t i = i_begin; i < i_end; ++i) {
    if (!((redo >> (i - i_begin)) & 1u)) continue;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    double ax = 0, ay = 0, az = 0, released = 0, smin = std::numeric_limits<double>::infinity();
    bool any = false;
    for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
      const double w = b.bond_factor(k);
      const double fm = row[b.material[j]].c * V2 * s * w / r;  // Eq. 2, acting before the check
      ax += fm * dx;
      ay += fm * dy;
      az += fm * dz;
      any = true;
      smin = std::min(smin, s);
      if (s > std::min(b.s0[i], b.s0[j])) {
        b.bond_code[k] |= kBondBroken;
        released += 0.25 * row[b.material[j]].c * s * s * e.r0 * w * V2;  // half of 1/2 c s^2 |xi| V V
        ++broken;
      }
    });
    b.f[0][i] += ax;
    b.f[1][i] += ay;
    b.f[2][i] += az;
    b.released_energy[i] += released;
    const double s00 = row[b.material[i]].critical_stretch;
    b.s0_next[i] = any ? s00 - b.alpha[b.material[i]] * smin : std::numeric_limits<double>::infinity();
  }
  }
  if (update_s0) std::swap(b.s0, b.s0_next);
  return broken;
}

uint64_t bond_forces(PdBody& b, Compression law) {
  switch (law) {
    case Compression::Elastic: return dispatch<Compression::Elastic>(b);
    case Compression::Capped: return dispatch<Compression::Capped>(b);
    case Compression::Plastic: return dispatch<Compression::Plastic>(b);
  }
  return 0;
}

double kinetic_energy(const PdBody& b) {
  return deterministic_sum(b.n, [&](size_t i) {
    return 0.5 * b.mass[i] * (b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]);
  });
}


// The law's force stretch and energy (int f ds per unit |xi| V_i V_j nu) of bond k at stretch s.
inline double law_force_stretch(Compression law, const BondParams& p, double s, const PdBody& b, uint32_t k) {
  if (law == Compression::Capped) return PmbBond::capped_stretch(s, p);
  if (law == Compression::Plastic) return s - b.bond_plastic[k];
  return s;
}
inline double law_energy(Compression law, const BondParams& p, double s, const PdBody& b, uint32_t k) {
  if (law == Compression::Capped) return PmbBond::capped_energy(s, p);
  const double el = law == Compression::Plastic ? s - b.bond_plastic[k] : s;
  return 0.5 * p.c * el * el;
}

// Energy of i's half of each of its intact bonds under the law.
double particle_bond_energy(const PdBody& b, size_t i, Compression law) {
  double en = 0;
  const BondParams* row = &b.pair[b.material[i] * b.nmat];
  for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double, double, double, double) {
    en += 0.5 * law_energy(law, row[b.material[j]], s, b, k) * e.r0 * b.bond_factor(k) * b.volume[i] * b.volume[j];
  });
  return en;
}

double particle_damage(const PdBody& b, size_t i) {
  if (b.family_volume[i] == 0) return 0.0;  // never had bonds: nothing to lose (Eq. 7 is 0/0)
  double intact = 0;
  for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k)
    if (!(b.bond_code[k] & kBondBroken)) intact += b.volume[b.bond_j[k]];
  return 1.0 - intact / b.family_volume[i];
}

double bond_energy(const PdBody& b, Compression law) {
  return deterministic_sum(b.n, [&](size_t i) { return particle_bond_energy(b, i, law); });
}

void compute_damage(const PdBody& b, std::vector<double>& damage) {
  damage.assign(b.n, 0.0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) damage[i] = particle_damage(b, i);
}

uint64_t broken_bond_count(const PdBody& b) {
  uint64_t c = 0;
#pragma omp parallel for reduction(+ : c)
  for (size_t k = 0; k < b.bond_code.size(); ++k) c += (b.bond_code[k] & kBondBroken) ? 1 : 0;
  return c;
}

double observe_bonds(const PdBody& b, Compression law, std::vector<double>& damage, std::vector<double>& s6,
                     std::vector<double>& vm) {
  damage.resize(b.n);
  s6.assign(6 * b.n, 0.0);
  vm.assign(b.n, 0.0);
  std::vector<double> energy(b.n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    double t[6] = {0, 0, 0, 0, 0, 0}, en = 0, intact = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for_intact_bonds(b, i, [&](uint32_t k, uint32_t j, const StencilEntry& e, double s, double r, double dx, double dy, double dz) {
      const BondParams& p = row[b.material[j]];
      const double vv = b.bond_factor(k) * b.volume[i] * b.volume[j];
      intact += b.volume[j];
      en += 0.5 * law_energy(law, p, s, b, k) * e.r0 * vv;
      const double fm = p.c * law_force_stretch(law, p, s, b, k) * vv / r;
      const double f[3] = {fm * dx, fm * dy, fm * dz};
      t[0] += dx * f[0]; t[1] += dy * f[1]; t[2] += dz * f[2];
      t[3] += dx * f[1]; t[4] += dy * f[2]; t[5] += dx * f[2];
    });
    damage[i] = b.family_volume[i] == 0 ? 0.0 : 1.0 - intact / b.family_volume[i];  // Eq. 7; never bonded: 0
    energy[i] = en;
    // virial stress sigma_i = 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij
    const double inv = 0.5 / b.volume[i];
    double* q = &s6[6 * i];
    for (int c = 0; c < 6; ++c) q[c] = t[c] * inv;
    vm[i] = std::sqrt(0.5 * ((q[0] - q[1]) * (q[0] - q[1]) + (q[1] - q[2]) * (q[1] - q[2]) + (q[2] - q[0]) * (q[2] - q[0])) +
                      3.0 * (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]));
  }
  return deterministic_sum(b.n, [&](size_t i) { return energy[i]; });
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
