// The tiled bond kernel: every intact bond computed once (Eq. 1-6), its force added to the lower-
// index end and subtracted from the other (Newton's third law holds exactly), vectorised across
// the kTile consecutive particles of a tile. Along a lattice run the partners of one stencil offset
// are consecutive, so their displacements and forces are loaded and stored contiguously; where
// they are not (periodic wrap), they are gathered. Chunks of tiles, each run by one thread in tile
// order, follow the colour order of ChunkQueue (core/chunk_queue.hpp), so every particle sums its
// terms in the same order for any number of threads.
#include <omp.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#if defined(__AVX512F__) && defined(__AVX512VL__)  // (the tile kernels use 256-bit masked forms too)
#include <immintrin.h>
#endif

#include "pdlee/core/chunk_queue.hpp"
#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/bond_law.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

namespace {

// Calls fn(e, t, i, j) for every intact bond of the tiles: entry e, lane t, owner i, partner j.
template <class F>
void for_tile_bonds(const BondTiles& T, F&& fn) {
  for (size_t tile = 0; tile < T.tile_i0.size(); ++tile)
    for (uint32_t e = T.entry_offset[tile]; e < T.entry_offset[tile + 1]; ++e) {
      const TileEntry& en = T.entry[e];
      for (unsigned t = 0; t < kTile; ++t)
        if ((en.mask >> t) & 1u) fn(e, t, T.tile_i0[tile] + t, en.gathered() ? T.gather_j[kTile * en.j + t] : en.j + t);
    }
}

// The plastic law's first tiled call: the set of each intact bond from its owner's row into its slot.
void fill_plastic_slots(PdBody& b) {
  BondTiles& T = b.tiles;
  T.plastic.assign(kTile * T.entry.size(), 0.0f);
  if (!b.bond_plastic.empty())
    for_tile_bonds(T, [&](size_t e, unsigned t, size_t i, size_t) {
      const float sp = b.bond_plastic[b.find_bond(i, T.entry[e].q)];
      T.plastic[kTile * e + t] = sp;
      if (sp != 0.0f) T.entry[e].flags |= TileEntry::kHasSet;
    });
}

}  // namespace

std::vector<float> plastic_set(const PdBody& b) {
  const BondTiles& T = b.tiles;
  if (!T.holds_plastic()) return b.bond_plastic;
  std::vector<float> sp = b.bond_plastic;
  sp.resize(b.bonds(), 0.0f);
  for_tile_bonds(T, [&](size_t e, unsigned t, size_t i, size_t j) {
    const uint16_t q = T.entry[e].q;
    sp[b.find_bond(i, q)] = sp[b.find_bond(j, T.reverse[q])] = T.plastic[kTile * e + t];
  });
  return sp;
}

void PdBody::invalidate_tiles() {
  if (tiles.holds_plastic()) bond_plastic = plastic_set(*this);
  const uint64_t g = tiles.generation;
  tiles = BondTiles{};
  tiles.generation = g;
}

void build_bond_tiles(PdBody& b) {
  if (b.tiles.holds_plastic()) b.bond_plastic = plastic_set(b);  // (the rows hold the set again)
  BondTiles T;
  const size_t n = b.n, ns = b.stencil.size();
  T.reverse.assign(ns, 0);
  for (size_t q = 0; q < ns; ++q)
    for (size_t r = 0; r < ns; ++r)
      if (b.stencil[r].n[0] == -b.stencil[q].n[0] && b.stencil[r].n[1] == -b.stencil[q].n[1] &&
          b.stencil[r].n[2] == -b.stencil[q].n[2])
        T.reverse[q] = static_cast<uint16_t>(r);
  // Lattice cell of each particle, and the axis along which consecutive particles are most often
  // lattice neighbours (the numbering's fast axis, geometry/shapes.cpp).
  auto cell = [&](size_t i, int d) { return std::lround((b.X[d][i] - b.origin[d]) / b.spacing); };
  auto step_axis = [&](size_t i) {  // d if particle i is particle i-1's neighbour +1 along d, else -1
    int axis = -1;
    for (int d = 0; d < 3; ++d) {
      const long diff = cell(i, d) - cell(i - 1, d);
      if (diff == 1 && axis < 0)
        axis = d;
      else if (diff != 0)
        return -1;
    }
    return axis;
  };
  size_t count[3] = {0, 0, 0};
  for (size_t i = 1; i < n; ++i)
    if (const int a = step_axis(i); a >= 0) ++count[a];
  const int fast = static_cast<int>(std::max_element(count, count + 3) - count);
  // Tiles along the runs.
  for (size_t i = 0; i < n;) {
    size_t len = 1;
    while (len < kTile && i + len < n && step_axis(i + len) == fast) ++len;
    T.tile_i0.push_back(static_cast<uint32_t>(i));
    T.tile_lanes.push_back(static_cast<uint8_t>(len));
    i += len;
  }
  const size_t nt = T.tile_i0.size();
  // Entries: per tile, the owned intact bonds grouped by stencil offset, ordered by the offset's
  // component along the fast axis, so that successive entries write to different runs (a store
  // overlapping one still in flight would stall the next load).
  std::vector<uint16_t> qorder(ns);
  for (size_t q = 0; q < ns; ++q) qorder[q] = static_cast<uint16_t>(q);
  std::stable_sort(qorder.begin(), qorder.end(),
                   [&](uint16_t a, uint16_t c) { return b.stencil[a].n[fast] < b.stencil[c].n[fast]; });
  std::vector<int> rank(ns);
  for (size_t r = 0; r < ns; ++r) rank[qorder[r]] = static_cast<int>(r);
  T.entry_offset.assign(nt + 1, 0);
  T.tile_uniform.assign(nt, 1);
  size_t max_offset = 1;
  struct Bond {
    uint16_t q;
    uint8_t t;
    uint32_t j;
    uint32_t k;
  };
  std::vector<Bond> bonds;
  for (size_t tile = 0; tile < nt; ++tile) {
    const size_t i0 = T.tile_i0[tile];
    bonds.clear();
    for (size_t t = 0; t < T.tile_lanes[tile]; ++t) {
      const size_t i = i0 + t;
      if (b.material[i] != b.material[i0]) T.tile_uniform[tile] = 0;
      for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
        const uint32_t j = b.partner(i, k);
        if ((b.bond_code[k] & kBondBroken) || j <= i) continue;  // owned by its lower-index end
        if (b.material[j] != b.material[i0]) T.tile_uniform[tile] = 0;
        bonds.push_back({static_cast<uint16_t>(b.bond_code[k]), static_cast<uint8_t>(t), j, k});
        max_offset = std::max(max_offset, size_t(j - i));
      }
    }
    std::stable_sort(bonds.begin(), bonds.end(), [&](const Bond& a, const Bond& c) { return rank[a.q] < rank[c.q]; });
    for (size_t p = 0; p < bonds.size();) {
      size_t e = p;
      while (e < bonds.size() && bonds[e].q == bonds[p].q) ++e;
      TileEntry en{};
      en.q = bonds[p].q;
      bool contiguous = true, one_pair = true;
      for (size_t r = p; r < e; ++r) {
        en.mask |= static_cast<uint8_t>(1u << bonds[r].t);
        contiguous = contiguous && bonds[r].j - bonds[r].t == bonds[p].j - bonds[p].t;
        one_pair = one_pair && b.material[i0 + bonds[r].t] == b.material[i0 + bonds[p].t] &&
                   b.material[bonds[r].j] == b.material[bonds[p].j];
      }
      if (one_pair) en.flags |= TileEntry::kOnePair;
      if (contiguous) {
        en.j = bonds[p].j - bonds[p].t;
      } else {
        en.flags |= TileEntry::kGathered;
        en.j = static_cast<uint32_t>(T.gather_j.size() / kTile);
        T.gather_j.resize(T.gather_j.size() + kTile, static_cast<uint32_t>(i0));  // idle lanes: a valid index
        for (size_t r = p; r < e; ++r) T.gather_j[kTile * en.j + bonds[r].t] = bonds[r].j;
      }
      if (b.per_bond_scale) {
        T.scale.resize(T.scale.size() + kTile, 0.0f);
        for (size_t r = p; r < e; ++r) T.scale[T.scale.size() - kTile + bonds[r].t] = b.bond_scale[bonds[r].k];
      }
      T.entry.push_back(en);
      p = e;
    }
    T.entry_offset[tile + 1] = static_cast<uint32_t>(T.entry.size());
  }
  // Chunks of about equal work (tile entries: one vector operation each), each at least
  // (max_offset + 1) / span particles long, so that a bond reaches at most `span` chunks on and
  // chunks closer than span + 1 never run at once (ChunkQueue's colours). Equal particle counts
  // left the last chunk, whose forward bonds leave the body, light, and the thread running it idle.
  // Span 1 gives bodies of fewer than 16 times the largest offset too few chunks for the threads to
  // even out uneven cores (with 4 chunks each thread runs half): those take span 2, twice as many
  // chunks. With span 1 the count is a multiple of 4 where the body allows (kept from the barrier
  // schedule). Measurements of each choice: docs/performance.md ("The bond kernel's chunks"). The
  // chunks depend on the lattice only, so the sums do not depend on the threads.
  const size_t span = n / (max_offset + kTile) < 16 ? 2 : 1;
  const size_t Lmin = (max_offset + span) / span, L = Lmin + kTile - 1;  // (Lmin = ceil((max_offset + 1) / span))
  size_t nchunk = n / L;
  if (span == 1) nchunk = nchunk >= 4 ? nchunk / 4 * 4 : nchunk >= 2 ? nchunk / 2 * 2 : 1;
  T.chunk_span = span;
  std::vector<size_t> work(nt + 1, 0);  // work of the tiles before each tile
  for (size_t tile = 0; tile < nt; ++tile)
    work[tile + 1] = work[tile] + (T.entry_offset[tile + 1] - T.entry_offset[tile]) + 1;
  T.chunk_offset.push_back(0);
  for (size_t k = 1, tile = 0; k < nchunk; ++k) {
    // Boundary k: the first tile from which the work before it reaches k / nchunk of the whole,
    // kept within [previous + Lmin, n - (nchunk - k) L], L = Lmin + kTile - 1. That range is at least
    // kTile - 1 particles wide (the previous boundary was at most n - (nchunk - k + 1) L), so it
    // holds a tile start, and the chunks after it still have room.
    const size_t lo = T.tile_i0[T.chunk_offset.back()] + Lmin, hi = n - (nchunk - k) * L;
    while (tile < nt && (work[tile] * nchunk < k * work[nt] || T.tile_i0[tile] < lo)) ++tile;
    while (tile > 0 && (tile == nt || T.tile_i0[tile] > hi)) --tile;
    assert(T.tile_i0[tile] >= lo && T.tile_i0[tile] <= hi);
    T.chunk_offset.push_back(static_cast<uint32_t>(tile));
  }
  T.chunk_offset.push_back(static_cast<uint32_t>(nt));
  T.built = true;
  T.generation = b.tiles.generation + 1;
  b.tiles = std::move(T);
}

namespace {

// The stencil columns of stencil_columns() (ns each): xi_x, xi_y, xi_z, |xi|, 1/|xi|, volume factor.
struct StencilCols {
  const double *sx, *sy, *sz, *sr0, *sinv, *sfac;
  static StencilCols of(const std::vector<double>& soa, size_t ns) {
    const double* p = soa.data();
    return {p, p + ns, p + 2 * ns, p + 3 * ns, p + 4 * ns, p + 5 * ns};
  }
};

// What a tile kernel reads: flat pointers, so that the compiler sees no aliasing through the body.
struct TileCtx {
  const double *ux, *uy, *uz;
  double *fx, *fy, *fz;
  const int32_t* mat;
  int nm;
  const double *pcvv, *psc, *pys, *pc;  // nm x nm: c V^2, critical stretch, yield stretch, c
  StencilCols st;
  const float* scale;
  const uint32_t* gj;
  const double* s0;  // LAMMPS rule: s0 of the previous step
  double* smin;      // LAMMPS rule: smallest stretch of each particle's intact bonds
  double V2;
  bool update;        // LAMMPS rule: false on the set-up call (no bond fails, s0 untouched)
  const double* pck;  // nm x nm: contact stiffness x V^2; null: no bonded contact
  const double* sd0;  // per stencil entry: contact distance of the pair
  std::vector<std::pair<uint32_t, uint32_t>>* broken;  // this thread's log of broken bonds
  float* plastic;  // the plastic law: the set s_p, kTile per entry (BondTiles::plastic)
  double* pw;      // the plastic law: the plastic work booked at each particle
  // Optional (null: none): per particle the bonds' virial sum_j (x_j - x_i) (x) f_ij, component c
  // (xx yy zz xy yz xz) of particle i at s6[c n + i], added to; the bond part only, as observe_bonds
  double* s6 = nullptr;
  size_t n = 0;
};

// Breaks the bonds of entry e in lanes `lanes` (stretches s[t]): both directed copies in the rows,
// the entry's mask, half of the released energy at each end. Rare: scalar.
template <class Law>
uint64_t break_lanes(PdBody& b, const TileCtx& c, size_t e, size_t i0, unsigned lanes, const double* s) {
  TileEntry& en = b.tiles.entry[e];
  const uint16_t q = en.q, rq = b.tiles.reverse[q];
  const StencilEntry& st = b.stencil[q];
  uint64_t broken = 0;
  for (unsigned t = 0; t < kTile; ++t) {
    if (!((lanes >> t) & 1u)) continue;
    const size_t i = i0 + t, j = en.gathered() ? c.gj[kTile * en.j + t] : en.j + t;
    const size_t p = size_t(c.mat[i]) * c.nm + c.mat[j];
    const double w = b.per_bond_scale ? static_cast<double>(c.scale[kTile * e + t]) : st.volume_factor;
    const double half = half_released_energy(c.pc[p], Law::released_stretch(s[t], c.psc[p]), st.r0, w, c.V2);
    b.released_energy[i] += half;
    b.released_energy[j] += half;
    // (a row holds each stencil entry at most once: the code alone finds the bond)
    for (const auto& [at, code] : {std::pair<size_t, uint16_t>{i, q}, {j, rq}}) {
      const uint32_t k = b.find_bond(at, code);
      assert(k < b.bond_offset[at + 1]);  // (the rows hold both copies of every bond)
      if (k < b.bond_offset[at + 1]) b.bond_code[k] |= kBondBroken;
    }
    // a broken bond has no set (the row kernel's rule; its slot, outside the mask, is read no more)
    if (Law::plastic_history && !b.bond_plastic.empty())
      b.bond_plastic[b.find_bond(i, q)] = b.bond_plastic[b.find_bond(j, rq)] = 0.0f;
    en.mask = static_cast<uint8_t>(en.mask & ~(1u << t));
    // the contact list takes up the pairs whose repulsion this kernel gave (the others it has)
    if (c.pck && c.sd0[q] > 0) c.broken->emplace_back(static_cast<uint32_t>(i), static_cast<uint32_t>(j));
    broken += 2;
  }
  return broken;
}

#if defined(__AVX512F__) && defined(__AVX512VL__)
static_assert(kTile == 8, "one AVX-512 vector of doubles per tile");

// 1/sqrt(d2) to about 1 ulp: the 14-bit estimate and two Newton steps (a square root and a division
// cost several times more here; Eq. 2 needs 1/r and Eq. 4 r = d2/r).
inline __m512d inv_sqrt(__m512d d2) {
  const __m512d half = _mm512_set1_pd(0.5), three_halves = _mm512_set1_pd(1.5);
  __m512d y =
      _mm512_mask_rsqrt14_pd(_mm512_setzero_pd(), 0xFF, d2);  // (the unmasked form trips GCC 12 -Wmaybe-uninitialized)
  const __m512d hd2 = _mm512_mul_pd(half, d2);
  y = _mm512_mul_pd(y, _mm512_fnmadd_pd(hd2, _mm512_mul_pd(y, y), three_halves));
  return _mm512_mul_pd(y, _mm512_fnmadd_pd(hd2, _mm512_mul_pd(y, y), three_halves));
}

// The partners' values of one entry: contiguous from p + j, or gathered.
inline __m512d load_j(__mmask8 m, const double* p, const TileEntry& en, __m256i idx) {
  return en.gathered() ? _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, idx, p, 8)
                       : _mm512_maskz_loadu_pd(m, p + en.j);
}
inline void store_j(__mmask8 m, double* p, const TileEntry& en, __m256i idx, __m512d v) {
  if (en.gathered())
    _mm512_mask_i32scatter_pd(p, m, idx, v, 8);
  else
    _mm512_mask_storeu_pd(p + en.j, m, v);
}

// What the force and the observer kernels share (their contexts, TileCtx and ObsCtx, name the same
// fields). Per tile: its first particle, its lanes, their displacements and materials, and the pair
// index of the first particle's material with itself.
struct TileStart {
  size_t i0;
  __mmask8 lanes;
  __m512d xi, yi, zi;
  __m256i mi;
  size_t p0;
};
template <class Ctx>
inline TileStart tile_start(const BondTiles& T, const Ctx& c, size_t tile) {
  const size_t i0 = T.tile_i0[tile];
  const auto lanes = static_cast<__mmask8>((1u << T.tile_lanes[tile]) - 1u);
  return {i0,
          lanes,
          _mm512_maskz_loadu_pd(lanes, c.ux + i0),
          _mm512_maskz_loadu_pd(lanes, c.uy + i0),
          _mm512_maskz_loadu_pd(lanes, c.uz + i0),
          _mm256_maskz_loadu_epi32(lanes, c.mat + i0),
          size_t(c.mat[i0]) * c.nm + c.mat[i0]};
}
// Per entry: the partners' indices where gathered, and the lanes' bond vectors, Eq. 4 (the
// reference vector plus the displacement difference).
struct EntryBonds {
  __m256i idx;
  __m512d dx, dy, dz;
};
template <class Ctx>
inline EntryBonds entry_bonds(const Ctx& c, const TileEntry& en, __mmask8 m, __m512d xi, __m512d yi, __m512d zi) {
  const size_t q = en.q;
  const __m256i idx = en.gathered() ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.gj + kTile * en.j))
                                    : _mm256_setzero_si256();
  return {idx, _mm512_add_pd(_mm512_set1_pd(c.st.sx[q]), _mm512_sub_pd(load_j(m, c.ux, en, idx), xi)),
          _mm512_add_pd(_mm512_set1_pd(c.st.sy[q]), _mm512_sub_pd(load_j(m, c.uy, en, idx), yi)),
          _mm512_add_pd(_mm512_set1_pd(c.st.sz[q]), _mm512_sub_pd(load_j(m, c.uz, en, idx), zi))};
}
// The material pair of an entry whose lanes all join the same two materials (TileEntry::kOnePair;
// layers are slabs across the runs, so an entry's partners are mostly of one material).
template <class Ctx>
inline size_t entry_pair(const Ctx& c, const TileEntry& en, __mmask8 m, size_t i0) {
  const unsigned t0 = static_cast<unsigned>(__builtin_ctz(m));
  return size_t(c.mat[i0 + t0]) * c.nm + c.mat[en.gathered() ? c.gj[kTile * en.j + t0] : en.j + t0];
}
// Each lane's pair-table index (an entry across a material boundary); mi: the tile's materials.
template <class Ctx>
inline __m256i entry_pairs(const Ctx& c, const TileEntry& en, __mmask8 m, __m256i idx, __m256i mi) {
  const __m256i mj = en.gathered() ? _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), m, idx, c.mat, 4)
                                   : _mm256_maskz_loadu_epi32(m, c.mat + en.j);
  return _mm256_add_epi32(_mm256_mullo_epi32(mi, _mm256_set1_epi32(c.nm)), mj);
}

template <class Law, bool PerBond, bool Uniform>
uint64_t tile_forces(PdBody& b, const TileCtx& c, size_t tile) {
  constexpr bool lammps = !Law::breaks_before_acting, plastic = Law::plastic_history;
  const BondTiles& T = b.tiles;
  const auto [i0, lanes, xi, yi, zi, mi, p0] = tile_start(T, c, tile);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d ccvv = _mm512_set1_pd(c.pcvv[p0]), csc = _mm512_set1_pd(c.psc[p0]), cys = _mm512_set1_pd(c.pys[p0]);
  __m512d s0i = zero, smin_i = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  if constexpr (lammps) s0i = _mm512_maskz_loadu_pd(lanes, c.s0 + i0);
  __m512d ax = zero, ay = zero, az = zero, pwi = zero;
  __m512d a6[6] = {zero, zero, zero, zero, zero, zero};  // the virial of the tile's particles (c.s6)
  uint64_t broken = 0;
  for (uint32_t e = T.entry_offset[tile]; e < T.entry_offset[tile + 1]; ++e) {
    const TileEntry& en = T.entry[e];
    const __mmask8 m = en.mask;
    if (!m) continue;
    const size_t q = en.q;
    const auto [idx, dx, dy, dz] = entry_bonds(c, en, m, xi, yi, zi);
    const __m512d d2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __m512d y = inv_sqrt(d2);
    __m512d r = _mm512_mul_pd(d2, y);
    __m512d s = _mm512_mul_pd(_mm512_sub_pd(r, _mm512_set1_pd(c.st.sr0[q])), _mm512_set1_pd(c.st.sinv[q]));
    __m512d cvv = ccvv, sc = csc, ys = cys;
    size_t pair = p0;  // the material pair of every lane, when they share one
    const bool one_pair = Uniform || (en.flags & TileEntry::kOnePair);
    __m256i pi = _mm256_setzero_si256();  // else each lane's
    if (!one_pair) {
      pi = entry_pairs(c, en, m, idx, mi);
      cvv = _mm512_mask_i32gather_pd(zero, m, pi, c.pcvv, 8);
      sc = _mm512_mask_i32gather_pd(zero, m, pi, c.psc, 8);
      if constexpr (Law::uses_yield) ys = _mm512_mask_i32gather_pd(zero, m, pi, c.pys, 8);
    } else if constexpr (!Uniform) {
      pair = entry_pair(c, en, m, i0);
      cvv = _mm512_set1_pd(c.pcvv[pair]);
      sc = _mm512_set1_pd(c.psc[pair]);
      ys = _mm512_set1_pd(c.pys[pair]);
    }
    const __m512d w = PerBond ? _mm512_cvtps_pd(_mm256_loadu_ps(c.scale + kTile * e)) : _mm512_set1_pd(c.st.sfac[q]);
    __m512d sp = zero, sa = s;  // the set, and the stretch the law acts with: s, or s - s_p
    __mmask8 near = 0;          // the plastic law: lanes whose yield or break is decided on the rows' stretch
    if constexpr (plastic) {
      if (en.flags & TileEntry::kHasSet) {  // (most entries never yield: their slots stay unread)
        sp = _mm512_cvtps_pd(_mm256_loadu_ps(c.plastic + kTile * e));
        sa = _mm512_sub_pd(s, sp);
      }
      // Lanes within 1e-10 of s_yc or s_c (rsqrt14 and two Newton steps put s within about 1e-15
      // of the rows'): the entry's stretch again as the rows measure it (length2's order, a
      // correctly rounded root), so that every set, yield and break is the rows' to the bit. Far
      // from both, nothing moves or breaks either way.
      const __m512d band = _mm512_set1_pd(1e-10);
      near = static_cast<__mmask8>(_mm512_mask_cmp_pd_mask(m, sa, _mm512_add_pd(ys, band), _CMP_LT_OQ) |
                                   _mm512_mask_cmp_pd_mask(m, sa, _mm512_sub_pd(sc, band), _CMP_GT_OQ));
      if (near) {
        r = _mm512_sqrt_pd(_mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz))));
        s = _mm512_mul_pd(_mm512_sub_pd(r, _mm512_set1_pd(c.st.sr0[q])), _mm512_set1_pd(c.st.sinv[q]));
        sa = _mm512_sub_pd(s, sp);
      }
    }
    __mmask8 act = m, brk = 0;
    if constexpr (lammps) {
      // every intact bond acts this step; it breaks afterwards (LammpsBond::breaks)
      smin_i = _mm512_mask_min_pd(smin_i, m, smin_i, s);
      if (c.update) {
        const __m512d sminj = load_j(m, c.smin, en, idx);
        store_j(m, c.smin, en, idx, _mm512_min_pd(sminj, s));
        brk = m & Law::breaks(Lanes(s), Lanes(s0i), Lanes(load_j(m, c.s0, en, idx)));
      }
    } else {
      brk = m & Law::breaks(Lanes(sa), Lanes(sc));  // breaks before it acts
      act = static_cast<__mmask8>(m & ~brk);
    }
    if constexpr (plastic) {
      // Eq. 6 with a set: s_p follows s below s_yc; the move's work, half at each end (only near
      // s_yc: elsewhere yield() moves nothing and returns s - s_p)
      if (near & act) {
        const auto yl = Law::yield(Lanes(s), Lanes(sp), Lanes(ys));
        const __mmask8 moved = _mm512_mask_cmp_pd_mask(act, yl.work.v, zero, _CMP_GT_OQ);
        if (moved) {
          b.tiles.entry[e].flags |= TileEntry::kHasSet;
          _mm256_mask_storeu_ps(c.plastic + kTile * e, moved, _mm512_cvtpd_ps(yl.sp.v));
          const __m512d h = half_bond_energy(Lanes(cvv), Lanes(w), yl.work, Lanes(c.st.sr0[q])).v;
          pwi = _mm512_mask_add_pd(pwi, moved, pwi, h);
          store_j(moved, c.pw, en, idx, _mm512_add_pd(load_j(moved, c.pw, en, idx), h));
        }
        sa = yl.elastic.v;
      }
    }
    const __m512d sf = Law::force_stretch(Lanes(sa), Lanes(ys)).v;  // Eq. 6
    // Eq. 2: f = c s (xi + eta) / r, times V^2 and the volume factor
    __m512d fm = _mm512_maskz_mul_pd(act, bond_force_magnitude(Lanes(cvv), Lanes(sf), Lanes(w)).v, y);
    if (c.s6) {
      // the virial, as tile_observe takes it after the step: the bonds intact then, at both ends
      const auto keep = static_cast<__mmask8>(m & ~brk);
      const __m512d fb = _mm512_maskz_mov_pd(keep, fm);
      const __m512d fx = _mm512_mul_pd(fb, dx), fy = _mm512_mul_pd(fb, dy), fz = _mm512_mul_pd(fb, dz);
      const __m512d t[6] = {_mm512_mul_pd(dx, fx), _mm512_mul_pd(dy, fy), _mm512_mul_pd(dz, fz),
                            _mm512_mul_pd(dx, fy), _mm512_mul_pd(dy, fz), _mm512_mul_pd(dx, fz)};
      for (int k = 0; k < 6; ++k) {
        a6[k] = _mm512_add_pd(a6[k], t[k]);
        double* col = c.s6 + k * c.n;
        store_j(keep, col, en, idx, _mm512_add_pd(load_j(keep, col, en, idx), t[k]));
      }
    }
    if (c.pck) {
      // short-range repulsion of a crushed bonded pair (pd/contact.hpp)
      const __m512d d0 = _mm512_set1_pd(c.sd0[q]);
      // (not a bond that breaks now: the contact list takes that pair from this step on)
      const __mmask8 touch = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(m & ~brk), r, d0, _CMP_LT_OQ);
      if (touch) {
        const __m512d k = one_pair ? _mm512_set1_pd(c.pck[pair]) : _mm512_mask_i32gather_pd(zero, m, pi, c.pck, 8);
        fm = _mm512_mask_sub_pd(fm, touch, fm,
                                _mm512_mul_pd(LinearRepulsion::force_magnitude(Lanes(k), Lanes(d0), Lanes(r)).v, y));
        act = static_cast<__mmask8>(act | touch);
      }
    }
    const __m512d gx = _mm512_mul_pd(fm, dx), gy = _mm512_mul_pd(fm, dy), gz = _mm512_mul_pd(fm, dz);
    ax = _mm512_add_pd(ax, gx);
    ay = _mm512_add_pd(ay, gy);
    az = _mm512_add_pd(az, gz);
    store_j(act, c.fx, en, idx, _mm512_sub_pd(load_j(act, c.fx, en, idx), gx));
    store_j(act, c.fy, en, idx, _mm512_sub_pd(load_j(act, c.fy, en, idx), gy));
    store_j(act, c.fz, en, idx, _mm512_sub_pd(load_j(act, c.fz, en, idx), gz));
    if (brk) {
      double sv[kTile];
      _mm512_storeu_pd(sv, sa);
      broken += break_lanes<Law>(b, c, e, i0, brk, sv);
    }
  }
  _mm512_mask_storeu_pd(c.fx + i0, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, c.fx + i0), ax));
  _mm512_mask_storeu_pd(c.fy + i0, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, c.fy + i0), ay));
  _mm512_mask_storeu_pd(c.fz + i0, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, c.fz + i0), az));
  if (c.s6)
    for (int k = 0; k < 6; ++k) {
      double* col = c.s6 + k * c.n + i0;
      _mm512_mask_storeu_pd(col, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, col), a6[k]));
    }
  if constexpr (plastic)
    _mm512_mask_storeu_pd(c.pw + i0, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, c.pw + i0), pwi));
  if constexpr (lammps)
    if (c.update)
      _mm512_mask_storeu_pd(c.smin + i0, lanes, _mm512_min_pd(_mm512_maskz_loadu_pd(lanes, c.smin + i0), smin_i));
  return broken;
}

#else

// Portable lanes: the same operations, one lane at a time (sqrt and division instead of rsqrt14).
template <class Law, bool PerBond, bool Uniform>
uint64_t tile_forces(PdBody& b, const TileCtx& c, size_t tile) {
  constexpr bool lammps = !Law::breaks_before_acting;
  const BondTiles& T = b.tiles;
  const size_t i0 = T.tile_i0[tile], L = T.tile_lanes[tile];
  double ax[kTile] = {}, ay[kTile] = {}, az[kTile] = {}, smin_i[kTile];
  std::fill(smin_i, smin_i + kTile, std::numeric_limits<double>::infinity());
  uint64_t broken = 0;
  for (uint32_t e = T.entry_offset[tile]; e < T.entry_offset[tile + 1]; ++e) {
    const TileEntry& en = T.entry[e];
    const unsigned m = en.mask;
    if (!m) continue;
    const size_t q = en.q;
    unsigned brk = 0;
    double sv[kTile] = {};
    for (size_t t = 0; t < L; ++t) {
      if (!((m >> t) & 1u)) continue;
      const size_t i = i0 + t, j = en.gathered() ? c.gj[kTile * en.j + t] : en.j + t;
      const double dx = c.st.sx[q] + (c.ux[j] - c.ux[i]), dy = c.st.sy[q] + (c.uy[j] - c.uy[i]),
                   dz = c.st.sz[q] + (c.uz[j] - c.uz[i]);  // Eq. 4
      const double r = std::sqrt(length2(dx, dy, dz));
      const double s = (r - c.st.sr0[q]) * c.st.sinv[q];
      const size_t p = size_t(c.mat[i]) * c.nm + c.mat[j];
      const double w = PerBond ? static_cast<double>(c.scale[kTile * e + t]) : c.st.sfac[q];
      const double ys = Law::uses_yield ? c.pys[p] : 0.0;
      double sa = s;  // the stretch the law acts with: s, or s - s_p
      if constexpr (Law::plastic_history) sa = s - static_cast<double>(c.plastic[kTile * e + t]);
      sv[t] = sa;
      bool acts = true;
      if constexpr (lammps) {
        smin_i[t] = std::min(smin_i[t], s);
        if (c.update) {
          c.smin[j] = std::min(c.smin[j], s);
          if (Law::breaks(s, c.s0[i], c.s0[j])) brk |= 1u << t;
        }
      } else if (Law::breaks(sa, c.psc[p])) {
        brk |= 1u << t;
        acts = false;
      }
      if constexpr (Law::plastic_history) {
        if (acts) {  // Eq. 6 with a set, its work half at each end
          float& slot = c.plastic[kTile * e + t];
          const auto yl = Law::yield(s, static_cast<double>(slot), ys);
          slot = static_cast<float>(yl.sp);
          const double h = half_bond_energy(c.pcvv[p], w, yl.work, c.st.sr0[q]);
          c.pw[i] += h;
          c.pw[j] += h;
          sa = yl.elastic;
        }
      }
      const double sf = Law::force_stretch(sa, ys);                         // Eq. 6
      double fm = acts ? bond_force_magnitude(c.pcvv[p], sf, w) / r : 0.0;  // Eq. 2
      if (c.s6 && !((brk >> t) & 1u)) {  // the virial of the bonds intact after the step, at both ends
        const double fx = fm * dx, fy = fm * dy, fz = fm * dz;
        const double v6[6] = {dx * fx, dy * fy, dz * fz, dx * fy, dy * fz, dx * fz};
        for (size_t k = 0; k < 6; ++k) {
          c.s6[k * c.n + i] += v6[k];
          c.s6[k * c.n + j] += v6[k];
        }
      }
      if (c.pck && r < c.sd0[q] && !((brk >> t) & 1u)) {
        // short-range repulsion of a crushed bonded pair (not one breaking now)
        fm -= LinearRepulsion::force_magnitude(c.pck[p], c.sd0[q], r) / r;
        acts = true;
      }
      if (!acts) continue;
      ax[t] += fm * dx;
      ay[t] += fm * dy;
      az[t] += fm * dz;
      c.fx[j] -= fm * dx;
      c.fy[j] -= fm * dy;
      c.fz[j] -= fm * dz;
    }
    if (brk) broken += break_lanes<Law>(b, c, e, i0, brk, sv);
  }
  for (size_t t = 0; t < L; ++t) {
    c.fx[i0 + t] += ax[t];
    c.fy[i0 + t] += ay[t];
    c.fz[i0 + t] += az[t];
    if (lammps && c.update) c.smin[i0 + t] = std::min(c.smin[i0 + t], smin_i[t]);
  }
  return broken;
}

#endif

// What the tiled observers read, and their per-particle sums: 8 columns of n (the six virial
// components sum_j (x_j - x_i) (x) f_ij, the bond energy, the volume of the intact partners),
// summed where the results go (stress6, von_mises, damage), so no scratch the size of the body.
struct ObsCtx {
  const double *ux, *uy, *uz, *vol;
  const int32_t* mat;
  int nm;
  const double *pcvv, *pys;  // nm x nm: c V^2, yield stretch
  StencilCols st;
  const float* scale;
  const uint32_t* gj;
  double* col[8];
  const double* pck = nullptr;     // nm x nm: contact stiffness x V^2; null: no bonded contact
  const double* sd0 = nullptr;     // per stencil entry: contact distance of the pair (0 beyond the reach)
  double* contact = nullptr;       // per particle: repulsion energy of its crushed bonded pairs (owned here)
  const float* plastic = nullptr;  // the plastic law: the set s_p, kTile per entry
};

#if defined(__AVX512F__) && defined(__AVX512VL__)
// One tile's bonds, each once: the same tensor and half the energy at both ends (Eq. 7 counts the
// intact partners' volume). Vectorised like tile_forces; own sums in registers (the volume in
// memory, below), partners' in place.
template <class Law, bool PerBond, bool Uniform>
void tile_observe(const BondTiles& T, const ObsCtx& c, size_t tile) {
  const auto [i0, lanes, xi, yi, zi, mi, p0] = tile_start(T, c, tile);
  const __m512d zero = _mm512_setzero_pd(), vi = _mm512_maskz_loadu_pd(lanes, c.vol + i0);
  const __m512d ccvv = _mm512_set1_pd(c.pcvv[p0]), cys = _mm512_set1_pd(c.pys[p0]);
  __m512d a[7], ac = zero;  // ac: the crushed bonded pairs' repulsion energy
  for (auto& v : a) v = zero;
  for (uint32_t e = T.entry_offset[tile]; e < T.entry_offset[tile + 1]; ++e) {
    const TileEntry& en = T.entry[e];
    const __mmask8 m = en.mask;
    if (!m) continue;
    const size_t q = en.q;
    const auto [idx, dx, dy, dz] = entry_bonds(c, en, m, xi, yi, zi);
    const __m512d d2 = _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));  // (length2's order)
    // (a correctly rounded root, not rsqrt14: at rest r is then exactly r0, so the energy and stress
    // of an undeformed body are exactly 0; idle lanes get 1, not 1/0)
    const __m512d r = _mm512_sqrt_pd(_mm512_mask_mov_pd(_mm512_set1_pd(1.0), m, d2));
    if (c.pck && c.sd0[q] > 0) {
      // 1/2 k (d0 - r)^2 below d0 (the repulsion tile_forces applies), at the owning end
      const __m512d d0 = _mm512_set1_pd(c.sd0[q]);
      const __mmask8 touch = _mm512_mask_cmp_pd_mask(m, r, d0, _CMP_LT_OQ);
      if (touch) {
        __m512d k;
        if (Uniform)
          k = _mm512_set1_pd(c.pck[p0]);
        else if (en.flags & TileEntry::kOnePair)
          k = _mm512_set1_pd(c.pck[entry_pair(c, en, m, i0)]);
        else
          k = _mm512_mask_i32gather_pd(zero, m, entry_pairs(c, en, m, idx, mi), c.pck, 8);
        ac = _mm512_mask_add_pd(ac, touch, ac, LinearRepulsion::energy(Lanes(k), Lanes(d0), Lanes(r)).v);
      }
    }
    const __m512d y = _mm512_div_pd(_mm512_set1_pd(1.0), r);
    const __m512d s = _mm512_mul_pd(_mm512_sub_pd(r, _mm512_set1_pd(c.st.sr0[q])), _mm512_set1_pd(c.st.sinv[q]));
    __m512d cvv = ccvv, ys = cys;
    if constexpr (!Uniform) {
      if (en.flags & TileEntry::kOnePair) {
        const size_t pair = entry_pair(c, en, m, i0);
        cvv = _mm512_set1_pd(c.pcvv[pair]);
        ys = _mm512_set1_pd(c.pys[pair]);
      } else {
        const __m256i pi = entry_pairs(c, en, m, idx, mi);
        cvv = _mm512_mask_i32gather_pd(zero, m, pi, c.pcvv, 8);
        if constexpr (Law::uses_yield) ys = _mm512_mask_i32gather_pd(zero, m, pi, c.pys, 8);
      }
    }
    const __m512d w = PerBond ? _mm512_cvtps_pd(_mm256_loadu_ps(c.scale + kTile * e)) : _mm512_set1_pd(c.st.sfac[q]);
    Lanes sa(s);  // the stretch the law acts with: s, or s - s_p
    if constexpr (Law::plastic_history)
      if (en.flags & TileEntry::kHasSet) sa = Lanes(s) - Lanes(_mm512_cvtps_pd(_mm256_loadu_ps(c.plastic + kTile * e)));
    const Lanes sf = Law::force_stretch(sa, Lanes(ys)), g = Law::energy(sa, Lanes(ys));              // Eq. 6
    const __m512d fm = _mm512_maskz_mul_pd(m, bond_force_magnitude(Lanes(cvv), sf, Lanes(w)).v, y);  // Eq. 2, |f| / r
    const __m512d fx = _mm512_mul_pd(fm, dx), fy = _mm512_mul_pd(fm, dy), fz = _mm512_mul_pd(fm, dz);
    const __m512d t[8] = {_mm512_mul_pd(dx, fx),
                          _mm512_mul_pd(dy, fy),
                          _mm512_mul_pd(dz, fz),
                          _mm512_mul_pd(dx, fy),
                          _mm512_mul_pd(dy, fz),
                          _mm512_mul_pd(dx, fz),
                          _mm512_maskz_mov_pd(m, half_bond_energy(Lanes(cvv), Lanes(w), g, Lanes(c.st.sr0[q])).v),
                          load_j(m, c.vol, en, idx)};
    for (int k = 0; k < 7; ++k) {
      a[k] = _mm512_add_pd(a[k], t[k]);
      store_j(m, c.col[k], en, idx, _mm512_add_pd(load_j(m, c.col[k], en, idx), t[k]));
    }
    // The partners' volume is added in memory, one bond after another at both ends: a sum of equal
    // volumes then comes out exactly as the family volume it is compared with (Eq. 7: an intact
    // particle's damage is exactly 0).
    double* vol = c.col[7];
    _mm512_mask_storeu_pd(vol + i0, m, _mm512_add_pd(_mm512_maskz_loadu_pd(m, vol + i0), t[7]));
    store_j(m, vol, en, idx, _mm512_add_pd(load_j(m, vol, en, idx), vi));
  }
  for (int k = 0; k < 7; ++k) {
    double* col = c.col[k] + i0;
    _mm512_mask_storeu_pd(col, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, col), a[k]));
  }
  if (c.contact)
    _mm512_mask_storeu_pd(c.contact + i0, lanes, _mm512_add_pd(_mm512_maskz_loadu_pd(lanes, c.contact + i0), ac));
}
#endif

template <class Law>
uint64_t run_tiles(PdBody& b, bool update, const BondedContact* contact, ChunkWork rows, ChunkWork then,
                   double* stress6) {
  if (!b.tiles.built) build_bond_tiles(b);
  if (Law::plastic_history && !b.tiles.holds_plastic()) fill_plastic_slots(b);
  const size_t nm = b.nmat, np = nm * nm;
  const double V2 = b.volume.empty() ? 0.0 : b.volume[0] * b.volume[0];  // one cell volume on the lattice
  auto& scratch = b.tiles.scratch;
  std::vector<double>& tab = scratch.tab;
  tab.resize(5 * np);
  for (size_t p = 0; p < np; ++p) {
    tab[p] = b.pair[p].c * V2;
    tab[np + p] = b.pair[p].critical_stretch;
    tab[2 * np + p] = b.pair[p].yield_stretch;
    tab[3 * np + p] = b.pair[p].c;
    tab[4 * np + p] = b.pair[p].contact_k * V2;
  }
  const size_t ns = b.stencil.size();
  std::vector<double>& soa = scratch.soa;
  stencil_columns(b, 1, soa);  // + the bonded pairs' contact distance
  if (contact)
    for (size_t q = 0; q < ns; ++q) soa[6 * ns + q] = contact->of(b.stencil[q].r0);
  const int nthreads = omp_get_max_threads();
  auto& logs = scratch.logs;
  logs.resize(static_cast<size_t>(nthreads));
  for (auto& l : logs) l.clear();
  TileCtx c{b.u[0].data(),
            b.u[1].data(),
            b.u[2].data(),
            b.f[0].data(),
            b.f[1].data(),
            b.f[2].data(),
            b.material32.data(),
            static_cast<int>(nm),
            tab.data(),
            tab.data() + np,
            tab.data() + 2 * np,
            tab.data() + 3 * np,
            StencilCols::of(soa, ns),
            b.tiles.scale.data(),
            b.tiles.gather_j.data(),
            b.s0.data(),
            b.s0_next.data(),
            V2,
            update,
            contact ? tab.data() + 4 * np : nullptr,
            soa.data() + 6 * ns,
            nullptr,
            b.tiles.plastic.data(),
            b.plastic_work.data(),
            stress6,
            b.n};
  const auto& chunk = b.tiles.chunk_offset;
  const size_t nchunk = chunk.size() - 1;
  uint64_t broken = 0;
  auto tile = [&](const TileCtx& ctx, size_t t) -> uint64_t {
    const bool u = b.tiles.tile_uniform[t];
    if (b.per_bond_scale) return u ? tile_forces<Law, true, true>(b, ctx, t) : tile_forces<Law, true, false>(b, ctx, t);
    return u ? tile_forces<Law, false, true>(b, ctx, t) : tile_forces<Law, false, false>(b, ctx, t);
  };
  if (!scratch.queue || scratch.queue->size() != nchunk || scratch.queue->threads() != static_cast<size_t>(nthreads) ||
      scratch.queue->span() != b.tiles.chunk_span)
    scratch.queue = std::make_unique<ChunkQueue>(nchunk, static_cast<size_t>(nthreads), b.tiles.chunk_span);
  else
    scratch.queue->reset();
  ChunkQueue& queue = *scratch.queue;
#pragma omp parallel num_threads(nthreads) reduction(+ : broken)
  {
    const size_t me = static_cast<size_t>(omp_get_thread_num());
    TileCtx mine = c;
    // (the log in a local while the chunks run: as elements of one vector the threads' logs share
    // their headers' cache line)
    std::vector<std::pair<uint32_t, uint32_t>> log = std::move(logs[me]);
    mine.broken = &log;
    for (size_t ch; (ch = queue.take(me)) < nchunk; queue.done(ch)) {
      if (rows.run) rows.run(rows.ctx, b.chunk_begin(ch), b.chunk_begin(ch + 1));
      for (size_t t = chunk[ch]; t < chunk[ch + 1]; ++t) broken += tile(mine, t);
    }
    logs[me] = std::move(log);
    constexpr bool lammps = !Law::breaks_before_acting;
    if (then.run || (lammps && update)) {
#pragma omp barrier
      const auto [lo, hi] = b.thread_share(me, static_cast<size_t>(omp_get_num_threads()));
      if constexpr (lammps) {
        // s0 = s00 - alpha * (smallest stretch of the bonds intact at the start of the step), +inf
        // without; s0_next, where the tiles took the smallest stretches, is +inf again for the next call
        if (update)
          for (size_t i = lo; i < hi; ++i) {
            const int mi = b.material[i];
            const double sm = b.s0_next[i];
            const double s00 = b.pair[mi * nm + mi].critical_stretch;
            b.s0[i] = sm < std::numeric_limits<double>::infinity() ? LammpsBond::next_s0(s00, b.alpha[mi], sm) : sm;
            b.s0_next[i] = std::numeric_limits<double>::infinity();
          }
      }
      if (then.run) then.run(then.ctx, lo, hi);
    }
  }
  auto& log = b.tiles.broken_log;
  log.clear();
  for (const auto& l : logs) log.insert(log.end(), l.begin(), l.end());
  std::sort(log.begin(), log.end());  // (which thread broke which bond does not show)
  return broken;
}

template <class Law>
double observe_tiles(const PdBody& b, std::vector<double>& damage, std::vector<double>& s6, std::vector<double>& vm,
                     const BondedContact* contact, double* contact_energy) {
  const size_t n = b.n;
  const BondTiles& T = b.tiles;
  // per particle, in 8 columns of n: the six virial components sum_j (x_j - x_i) (x) f_ij (in s6,
  // component by component), the bond energy (in vm until the end) and the volume of the intact
  // partners (in damage until the end); each bond adds the same tensor and half its energy at both ends
  s6.assign(6 * n, 0.0);
  vm.assign(n, 0.0);
  damage.assign(n, 0.0);
  double* col[8] = {s6.data(),         s6.data() + n,     s6.data() + 2 * n, s6.data() + 3 * n,
                    s6.data() + 4 * n, s6.data() + 5 * n, vm.data(),         damage.data()};
  const double V2 = b.volume.empty() ? 0.0 : b.volume[0] * b.volume[0];
  const size_t nm = b.nmat, np = nm * nm, ns = b.stencil.size();
  std::vector<double> tab(3 * np);
  for (size_t p = 0; p < np; ++p) {
    tab[p] = b.pair[p].c * V2;
    tab[np + p] = b.pair[p].yield_stretch;
    tab[2 * np + p] = b.pair[p].contact_k * V2;
  }
  // The crushed bonded pairs' repulsion (the tiled force kernels apply it, BondedContact): their
  // energy per owning particle, summed like the bond energy.
  std::vector<double> sd0, pair_contact;
  if (contact && contact_energy) {
    sd0.resize(ns);
    for (size_t q = 0; q < ns; ++q) sd0[q] = contact->of(b.stencil[q].r0);
    pair_contact.assign(n, 0.0);
  }
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const std::vector<double> soa = stencil_columns(b);
  ObsCtx c{b.u[0].data(),   b.u[1].data(),       b.u[2].data(),
           b.volume.data(), b.material32.data(), static_cast<int>(nm),
           tab.data(),      tab.data() + np,     StencilCols::of(soa, ns),
           T.scale.data(),  T.gather_j.data(),   {col[0], col[1], col[2], col[3], col[4], col[5], col[6], col[7]}};
  if constexpr (Law::plastic_history) c.plastic = T.plastic.data();
  if (!pair_contact.empty()) {
    c.pck = tab.data() + 2 * np;
    c.sd0 = sd0.data();
    c.contact = pair_contact.data();
  }
  auto tile = [&](size_t t) {
    const bool u = T.tile_uniform[t];
    if (b.per_bond_scale) return u ? tile_observe<Law, true, true>(T, c, t) : tile_observe<Law, true, false>(T, c, t);
    return u ? tile_observe<Law, false, true>(T, c, t) : tile_observe<Law, false, false>(T, c, t);
  };
#else
  auto bond = [&](size_t i, size_t j, size_t q, double w, double sp) {
    const StencilEntry& e = b.stencil[q];
    const double dx = e.xi[0] + (b.u[0][j] - b.u[0][i]), dy = e.xi[1] + (b.u[1][j] - b.u[1][i]),
                 dz = e.xi[2] + (b.u[2][j] - b.u[2][i]);
    const double r = std::sqrt(length2(dx, dy, dz));  // (make_stencil's rounding: s = 0 at rest)
    const double s = (r - e.r0) * e.inv_r0 - sp;      // (the elastic part under the plastic law)
    const BondParams& p = b.params(b.material[i], b.material[j]);
    const double cvv = p.c * V2, g = Law::energy(s, p.yield_stretch);
    const double fm = bond_force_magnitude(cvv, Law::force_stretch(s, p.yield_stretch), w) / r;  // Eq. 2, 6
    const double t[7] = {dx * fm * dx,
                         dy * fm * dy,
                         dz * fm * dz,
                         dx * fm * dy,
                         dy * fm * dz,
                         dx * fm * dz,
                         half_bond_energy(cvv, w, g, e.r0)};
    for (int k = 0; k < 7; ++k) {
      col[k][i] += t[k];
      col[k][j] += t[k];
    }
    col[7][i] += b.volume[j];
    col[7][j] += b.volume[i];
    if (!pair_contact.empty() && r < sd0[q])  // a crushed bonded pair's repulsion energy, at the owner
      pair_contact[i] += LinearRepulsion::energy(tab[2 * np + size_t(b.material[i]) * nm + b.material[j]], sd0[q], r);
  };
  auto tile = [&](size_t tl) {
    for (uint32_t e = T.entry_offset[tl]; e < T.entry_offset[tl + 1]; ++e) {
      const TileEntry& en = T.entry[e];
      for (unsigned t = 0; t < kTile; ++t) {
        if (!((en.mask >> t) & 1u)) continue;
        const size_t j = en.gathered() ? T.gather_j[kTile * en.j + t] : en.j + t;
        bond(T.tile_i0[tl] + t, j, en.q,
             b.per_bond_scale ? static_cast<double>(T.scale[kTile * e + t]) : b.stencil[en.q].volume_factor,
             Law::plastic_history ? static_cast<double>(T.plastic[kTile * e + t]) : 0.0);
      }
    }
  };
#endif
  const auto& chunk = T.chunk_offset;
  const size_t nchunk = chunk.size() - 1;
  const int nthreads = omp_get_max_threads();
  ChunkQueue queue(nchunk, static_cast<size_t>(nthreads), T.chunk_span);
#pragma omp parallel num_threads(nthreads)
  {
    const size_t me = static_cast<size_t>(omp_get_thread_num());
    for (size_t ch; (ch = queue.take(me)) < nchunk; queue.done(ch))
      for (size_t t = chunk[ch]; t < chunk[ch + 1]; ++t) tile(t);
  }
  const double energy = deterministic_sum(n, [&](size_t i) { return vm[i]; });
  if (contact_energy)
    *contact_energy = pair_contact.empty() ? 0.0 : deterministic_sum(n, [&](size_t i) { return pair_contact[i]; });
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    damage[i] = b.family_volume[i] == 0 ? 0.0 : 1.0 - damage[i] / b.family_volume[i];  // Eq. 7; never bonded: 0
    // virial stress sigma_i = 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij
    const double inv = 0.5 / b.volume[i];
    double q[6];
    for (size_t k = 0; k < 6; ++k) q[k] = s6[k * n + i] *= inv;
    vm[i] = von_mises(q);
  }
  return energy;
}

}  // namespace

double observe_bonds(const PdBody& b, Compression law, std::vector<double>& damage, std::vector<double>& s6,
                     std::vector<double>& vm, const BondedContact* contact, double* contact_energy) {
  return with_bond_law(law, [&](auto l) {
    using Law = decltype(l);
    // (before the first force call there are no tiles, nor, for the plastic law, a set in them)
    if (!b.tiles.built || (Law::plastic_history && !b.tiles.holds_plastic())) {
      if (contact_energy) *contact_energy = std::numeric_limits<double>::quiet_NaN();  // (not summed here)
      return observe_bonds_directed(b, law, damage, s6, vm);
    }
    return observe_tiles<Law>(b, damage, s6, vm, contact, contact_energy);
  });
}

uint64_t bond_forces(PdBody& b, Compression law, const BondedContact* contact, ChunkWork rows, ChunkWork then,
                     double* stress6) {
  return with_bond_law(law, [&](auto l) { return run_tiles<decltype(l)>(b, true, contact, rows, then, stress6); });
}

uint64_t bond_forces_lammps(PdBody& b, bool update_s0, const BondedContact* contact, ChunkWork rows, ChunkWork then,
                            double* stress6) {
  return run_tiles<LammpsBond>(b, update_s0, contact, rows, then, stress6);
}

}  // namespace pdlee
