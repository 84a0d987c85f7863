#include "pdlee/pd/contact.hpp"

#include <algorithm>
#include <cmath>

#include <omp.h>
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#endif

#include "pdlee/core/archive.hpp"
#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/bond_law.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

double ShortRangeContact::lattice_skin(double dc) {
  const double cut0 = dc + 0.3;
  // shells of the simple cubic lattice lie at sqrt(k), k = 1, 2, 3, ...
  const double shell = std::sqrt(std::floor(cut0 * cut0) + 1.0);
  return std::max(0.3, shell - 0.02 - dc);
}

double ShortRangeContact::scan_displacements(const PdBody& b) {
  // Two bounds on |d_i - d_j| for the displacements d since the build: twice the largest |d|, and
  // the diagonal of the box that holds every d (each component of d_i - d_j lies within the box's
  // extent along it). The second is the smaller when the body moves mostly one way (a fragment
  // flying off, material pushed ahead of an indenter).
  ++scans_;
  movers_.clear();
  mover_drift_ = 0;
  movers_valid_ = false;
  gap_ = -1;
  if (b.n == 0) return 0;
  double m2 = 0;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const double th2 = 0.0625 * skin_ * skin_;  // movers: |d| > skin / 4
  const size_t limit = mover_limit(b.n);
  auto& found = scratch_.movers;
  found.resize(std::max<size_t>(found.size(), omp_get_max_threads()));
  for (auto& f : found) f.clear();  // (a smaller team leaves the others' buffers as they are)
#pragma omp parallel reduction(max : m2) reduction(min : lo[:3]) reduction(max : hi[:3])
  {
    // (static blocks in thread order: the threads' finds joined in order are ascending)
    std::vector<uint32_t> mine = std::move(found[omp_get_thread_num()]);  // (a local: see build)
    mine.clear();
#pragma omp for schedule(static) nowait
    for (size_t i = 0; i < b.n; ++i) {
      const double dx = b.u[0][i] - u_at_build_[0][i], dy = b.u[1][i] - u_at_build_[1][i],
                   dz = b.u[2][i] - u_at_build_[2][i];
      const double r2 = dx * dx + dy * dy + dz * dz;
      m2 = std::max(m2, r2);
      if (r2 > th2 && mine.size() <= limit) mine.push_back(static_cast<uint32_t>(i));
      lo[0] = std::min(lo[0], dx);
      lo[1] = std::min(lo[1], dy);
      lo[2] = std::min(lo[2], dz);
      hi[0] = std::max(hi[0], dx);
      hi[1] = std::max(hi[1], dy);
      hi[2] = std::max(hi[2], dz);
    }
    found[omp_get_thread_num()] = std::move(mine);
  }
  size_t count = 0;
  for (const auto& f : found) count += f.size();
  if (count <= limit) {
    for (const auto& f : found) movers_.insert(movers_.end(), f.begin(), f.end());
    movers_valid_ = true;
  }
  const double ex = hi[0] - lo[0], ey = hi[1] - lo[1], ez = hi[2] - lo[2];
  return std::min(2.0 * std::sqrt(m2), std::sqrt(ex * ex + ey * ey + ez * ez));
}

size_t ShortRangeContact::cell_ranges(const PdBody& b, const std::array<int, 3>& cc, size_t* ranges) const {
  // Without periodic axes the three cells along x of each (y, z) neighbour are consecutive in the
  // cell order, so one range each. Periodic axes with fewer than three cells reach one cell twice:
  // those ranges are left out the second time.
  const auto& nc = grid_n_;
  const auto& head = scratch_.head;
  size_t nr = 0;
  if (!(b.periodic[0] || b.periodic[1] || b.periodic[2])) {
    const int x0 = std::max(cc[0] - 1, 0), x1 = std::min(cc[0] + 1, nc[0] - 1);
    for (int z = std::max(cc[2] - 1, 0); z <= std::min(cc[2] + 1, nc[2] - 1); ++z)
      for (int y = std::max(cc[1] - 1, 0); y <= std::min(cc[1] + 1, nc[1] - 1); ++y) {
        const size_t row = (size_t(z) * nc[1] + y) * nc[0];
        ranges[nr++] = head[row + x0];
        ranges[nr++] = head[row + x1 + 1];
      }
    return nr;
  }
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int q[3] = {cc[0] + dx, cc[1] + dy, cc[2] + dz};
        bool ok = true;
        for (int d = 0; d < 3 && ok; ++d) {
          if (q[d] >= 0 && q[d] < nc[d]) continue;
          if (!b.periodic[d])
            ok = false;
          else
            q[d] = (q[d] + nc[d]) % nc[d];
        }
        if (!ok) continue;
        const size_t c = (size_t(q[2]) * nc[1] + q[1]) * nc[0] + q[0];
        bool seen = false;
        for (size_t a = 0; a < nr && !seen; a += 2) seen = ranges[a] == head[c] && ranges[a + 1] == head[c + 1];
        if (!seen && head[c] < head[c + 1]) {
          ranges[nr++] = head[c];
          ranges[nr++] = head[c + 1];
        }
      }
  return nr;
}

void ShortRangeContact::build(const PdBody& b) {
  ++rebuilds_;
  drift_ = 0;
  movers_.clear();
  movers_valid_ = false;
  broken_since_build_.clear();
  tiles_generation_ = b.tiles.generation;
  // the stencil entries within the bonded reach, from this body's stencil (O(stencil), per build)
  near_.clear();
  near_flag_.assign(b.stencil.size(), 0);
  for (size_t q = 0; bonded_by_kernel_ && q < b.stencil.size(); ++q)
    if (b.stencil[q].r0 <= bonded_reach_) {
      near_.push_back(static_cast<uint16_t>(q));
      near_flag_[q] = 1;
    }
  const size_t n = b.n;
  const double cut = distance_ + skin_, cut2 = cut * cut;
  // (Scratch arrays are kept between builds: fresh large allocations would fault their pages in
  // every time.)
  auto& x = scratch_.x;
  auto& xs = scratch_.xs;
  for (int d = 0; d < 3; ++d) {
    x[d].resize(n);
    xs[d].resize(n);
    u_at_build_[d].resize(n);
  }
  auto& head = scratch_.head;
  auto& order = scratch_.order;
  auto& cc = scratch_.cell;
  auto& cid = scratch_.cell_id;
  order.resize(n);
  cc.resize(n);
  cid.resize(n);
  offset_.resize(n + 1);
  offset_[0] = 0;
  const int nthreads = omp_get_max_threads();
  auto& buf = scratch_.rows;
  buf.resize(std::max<size_t>(buf.size(), nthreads));
  auto& stamps = scratch_.stamps;
  stamps.resize(std::max<size_t>(stamps.size(), nthreads));
  auto& cands = scratch_.candidates;
  cands.resize(std::max<size_t>(cands.size(), nthreads));
  // Each thread finds the rows of its consecutive particles into its own buffer, which is then
  // copied into place in particle order (the list does not depend on the threads). (Blocks handed
  // out as threads come free were slower: a thread then reads the cells of the other core's
  // particles; docs/performance.md.)
  const bool periodic = b.periodic[0] || b.periodic[1] || b.periodic[2];
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  auto& nc = grid_n_;
  auto& width = grid_width_;
  size_t ncell = 1;
  // One parallel region: on a small body each region's start costs as much as one of its loops.
#pragma omp parallel num_threads(nthreads)
  {
    // The current positions, wrapped into a periodic box, and their bounding box.
#pragma omp for schedule(static) reduction(min : lo[:3]) reduction(max : hi[:3])
    for (size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        const double w = wrapped(b, d, b.X[d][i] + b.u[d][i]);
        x[d][i] = w;
        lo[d] = std::min(lo[d], w);
        hi[d] = std::max(hi[d], w);
      }
#pragma omp single
    {
      // Fragments flown far would make the grid of the whole box huge: then the grid covers the
      // middle 99% of the particles on each open axis, and the others are clamped into its boundary
      // cells. That misses no pair (clamping never moves two particles' cells further apart), it
      // only puts the far ones into fuller cells.
      double cells = 1;
      for (int d = 0; d < 3; ++d) cells *= b.periodic[d] ? 1.0 : std::floor((hi[d] - lo[d]) / cut) + 1;
      if (cells > 8.0 * double(n) + 4096) {
        std::vector<double> c;
        for (int d = 0; d < 3; ++d) {
          if (b.periodic[d]) continue;
          c.assign(x[d].begin(), x[d].end());
          const size_t a = n / 200, z = n - 1 - n / 200;
          std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(a), c.end());
          lo[d] = c[a];
          std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(z), c.end());
          hi[d] = c[z];
        }
      }
      for (int d = 0; d < 3; ++d) {
        if (b.periodic[d]) {
          lo[d] = b.origin[d] - 0.5 * b.spacing;
          hi[d] = lo[d] + b.dims[d] * b.spacing;
          nc[d] = static_cast<int>(std::clamp(std::floor((hi[d] - lo[d]) / cut), 1.0, double(1 << 20)));
          width[d] = (hi[d] - lo[d]) / nc[d];
        } else {
          nc[d] = static_cast<int>(
              std::clamp(std::floor((hi[d] - lo[d]) / cut) + 1, 1.0, double(1 << 20)));  // (clamped before the cast)
          width[d] = cut;
        }
      }
      // and if the middle is still too wide, wider cells (at least `cut` wide, so still every pair)
      const double limit = 8.0 * double(n) + 4096, ncells = double(nc[0]) * nc[1] * nc[2];
      if (ncells > limit) {
        const double f = std::cbrt(ncells / limit);
        for (int d = 0; d < 3; ++d) {
          if (b.periodic[d]) continue;
          width[d] = cut * f;
          nc[d] = static_cast<int>(std::clamp(std::floor((hi[d] - lo[d]) / width[d]) + 1, 1.0, double(1 << 20)));
        }
      }
      ncell = size_t(nc[0]) * nc[1] * nc[2];
      head.assign(ncell + 1, 0);
      for (int d = 0; d < 3; ++d) grid_lo_[d] = lo[d];
    }
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      cc[i] = {cell_of(x[0][i], 0), cell_of(x[1][i], 1), cell_of(x[2][i], 2)};
      cid[i] = (size_t(cc[i][2]) * nc[1] + cc[i][1]) * nc[0] + cc[i][0];
    }
    // Counting sort into cells (on one thread: a pass over n indices; a parallel one needs three more
    // barriers and was no faster, docs/performance.md); the positions are then copied in cell order
    // so that a cell's candidates are read contiguously.
#pragma omp single
    {
      for (size_t i = 0; i < n; ++i) ++head[cid[i] + 1];
      for (size_t c = 0; c < ncell; ++c) head[c + 1] += head[c];
      auto& fill = scratch_.fill;
      fill.assign(head.begin(), head.end() - 1);
      for (size_t i = 0; i < n; ++i) order[fill[cid[i]]++] = static_cast<uint32_t>(i);
    }
#pragma omp for schedule(static)
    for (size_t p = 0; p < n; ++p)
      for (int d = 0; d < 3; ++d) {
        xs[d][p] = x[d][order[p]];
        u_at_build_[d][p] = b.u[d][p];  // (the displacements the next rebuild test measures from)
      }
    const int tid = omp_get_thread_num();
    // (each thread's buffers are moved into locals for the loop and back after it: as elements of one
    // vector their headers share a cache line, which every push_back then took from the other core)
    std::vector<uint32_t> out = std::move(buf[tid]);
    out.clear();
    // bonded_by_kernel: stamp[j] == i marks i's intact bond partners, which the list leaves out
    std::vector<uint32_t> stamp = std::move(stamps[tid]);
    if (bonded_by_kernel_) stamp.assign(n, UINT32_MAX);
    std::vector<uint32_t> cand = std::move(cands[tid]);
    size_t ranges[2 * 27], mine = n;  // mine: this thread's first row
#pragma omp for schedule(static) nowait
    for (size_t i = 0; i < n; ++i) {
      mine = std::min(mine, i);
      const size_t nr = cell_ranges(b, cc[i], ranges);  // the candidates, as ranges of the cell-ordered arrays
      if (bonded_by_kernel_) {
        for_each_near_bond(b, i, [&](uint32_t k) { stamp[b.partner(i, k)] = static_cast<uint32_t>(i); });
      }
      // the candidates within the cut-off, without branches (most pass or fail unpredictably), then
      // those that are not i's intact near bonds
      size_t room = 8;  // (the vector path stores 8 at a time)
      for (size_t a = 0; a < nr; a += 2) room += ranges[a + 1] - ranges[a];
      if (cand.size() < room) cand.resize(2 * room);
      uint32_t* cd = cand.data();
      size_t nc_in = 0;
      const double xi = x[0][i], yi = x[1][i], zi = x[2][i];
#if defined(__AVX512F__) && defined(__AVX512VL__)
      if (!periodic) {
        // 8 candidates at a time; the indices of those within the cut-off compressed in a register
        const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi),
                      vc = _mm512_set1_pd(cut2);
        for (size_t a = 0; a < nr; a += 2)
          for (size_t p = ranges[a]; p < ranges[a + 1]; p += 8) {
            const size_t left = ranges[a + 1] - p;
            const __mmask8 m = left >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << left) - 1);
            const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, &xs[0][p]), vx);
            const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, &xs[1][p]), vy);
            const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, &xs[2][p]), vz);
            const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
            const __mmask8 in = _mm512_mask_cmp_pd_mask(m, r2, vc, _CMP_LE_OQ);
            const __m256i idx = _mm256_maskz_loadu_epi32(m, &order[p]);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(cd + nc_in), _mm256_maskz_compress_epi32(in, idx));
            nc_in += static_cast<size_t>(__builtin_popcount(in));
          }
      } else
#endif
        for (size_t a = 0; a < nr; a += 2)
          for (size_t p = ranges[a]; p < ranges[a + 1]; ++p) {
            double ddx = xs[0][p] - xi, ddy = xs[1][p] - yi, ddz = xs[2][p] - zi;
            if (periodic) minimum_image(b, ddx, ddy, ddz);
            cd[nc_in] = order[p];
            nc_in += (ddx * ddx + ddy * ddy + ddz * ddz <= cut2);
          }
      const size_t row_start = out.size();
      for (size_t m = 0; m < nc_in; ++m)
        if (cd[m] != i && !(bonded_by_kernel_ && stamp[cd[m]] == i)) out.push_back(cd[m]);
      // rows in index order, so the sums do not depend on the skin (short rows: insertion sort); with
      // bonded_by_kernel the pairs broken since the build are added after the rows, so there the
      // last bits depend on when the list was built (not on the threads)
      for (size_t a = row_start + 1; a < out.size(); ++a)
        for (size_t c = a; c > row_start && out[c - 1] > out[c]; --c) std::swap(out[c - 1], out[c]);
      offset_[i + 1] = static_cast<uint32_t>(out.size() - row_start);
    }
#pragma omp barrier
    // join the rows in particle order
#pragma omp single
    {
      for (size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
      nbr_.resize(offset_[n]);
      if (lammps_) dist_.resize(offset_[n]);
    }
    if (!out.empty()) std::copy(out.begin(), out.end(), nbr_.begin() + offset_[mine]);
    buf[tid] = std::move(out);
    stamps[tid] = std::move(stamp);
    cands[tid] = std::move(cand);
    // LAMMPS rule: the contact distance of each pair, from the reference positions, once per build
    if (lammps_) {
#pragma omp barrier
#pragma omp for schedule(static)
      for (size_t i = 0; i < n; ++i)
        for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p) dist_[p] = pair_distance(b, i, nbr_[p]);
    }
  }
}

double ShortRangeContact::pair_distance(const PdBody& b, size_t i, size_t j) const {
  if (!lammps_) return distance_;
  double dx = b.X[0][j] - b.X[0][i], dy = b.X[1][j] - b.X[1][i], dz = b.X[2][j] - b.X[2][i];
  minimum_image(b, dx, dy, dz);
  return pair_contact_distance(std::sqrt(dx * dx + dy * dy + dz * dz), distance_, true);
}

template <bool Periodic, bool Lammps>
void ShortRangeContact::add_rows(PdBody& b, size_t lo, size_t hi) const {
  const double *X = b.X[0].data(), *Y = b.X[1].data(), *Z = b.X[2].data();
  const double *ux = b.u[0].data(), *uy = b.u[1].data(), *uz = b.u[2].data();
  for (size_t i = lo; i < hi; ++i) {
    if (offset_[i] == offset_[i + 1]) continue;  // (most rows, when the bond kernel has the bonded pairs)
    double ax = 0, ay = 0, az = 0;
    const double xi = X[i] + ux[i], yi = Y[i] + uy[i], zi = Z[i] + uz[i];
    for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p) {
      const uint32_t j = nbr_[p];
      double dx = (X[j] + ux[j]) - xi, dy = (Y[j] + uy[j]) - yi, dz = (Z[j] + uz[j]) - zi;
      if constexpr (Periodic) minimum_image(b, dx, dy, dz);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double d0 = Lammps ? dist_[p] : distance_;  // uniform rule: one distance, not stored
      if (r2 >= d0 * d0 || r2 == 0) continue;
      const double r = std::sqrt(r2);
      const double fm = -LinearRepulsion::force_magnitude(stiffness(b, i, j), d0, r) / r;
      ax += fm * dx;
      ay += fm * dy;
      az += fm * dz;
    }
    b.f[0][i] += ax;
    b.f[1][i] += ay;
    b.f[2][i] += az;
  }
}

void ShortRangeContact::add_rows(PdBody& b, size_t lo, size_t hi) const {
  const bool periodic = b.periodic[0] || b.periodic[1] || b.periodic[2];
  if (lammps_)
    periodic ? add_rows<true, true>(b, lo, hi) : add_rows<false, true>(b, lo, hi);
  else
    periodic ? add_rows<true, false>(b, lo, hi) : add_rows<false, false>(b, lo, hi);
}

double ShortRangeContact::pair_force(const PdBody& b, uint32_t i, uint32_t j, double d0, double& dx, double& dy,
                                     double& dz) const {
  const double r2 = separation(b, i, j, dx, dy, dz);
  if (r2 >= d0 * d0 || r2 == 0) return 0.0;
  const double r = std::sqrt(r2);
  return -LinearRepulsion::force_magnitude(stiffness(b, i, j), d0, r) / r;
}

void ShortRangeContact::prepare(PdBody& b, double moved) {
  // Rebuild when two particles may have come closer by the skin since the last build: a pair left
  // out (farther than distance + skin then) may be in contact only after that. `drift_` bounds the
  // largest change |d_i - d_j| from the callers' per-step bounds (each step adds at most twice the
  // step's largest displacement), so the exact pass over the particles runs only when the bound
  // passes the skin.
  // Past that, the few particles that move far (a fragment flying off, the material at an
  // indenter's front) would bring a rebuild every few steps, although they meet no new particle.
  // So a pass also lists the movers, displaced more than skin / 4 since the build. Until the steps'
  // displacements since that pass add up to skin / 4, every other particle stays within skin / 2
  // of its place at the build, so two of them cannot have come closer by the skin; the movers'
  // neighbourhoods are searched (cells of the build, and mover against mover) for the smallest gap
  // to a particle they do not list, and again once the steps since could have closed it; the list
  // is rebuilt when a mover comes within the contact distance of such a particle, or when there are
  // too many movers (mover_limit).
  // (new tiles: bonds may have been broken outside the kernels, which the list must see; the
  // tiles are built first, so that the kernel's first call does not make a new list necessary)
  if (bonded_by_kernel_ && !b.tiles.built) build_bond_tiles(b);
  bool rebuild = offset_.size() != b.n + 1 || (bonded_by_kernel_ && b.tiles.generation != tiles_generation_);
  if (!rebuild) {
    if (moved >= 0) {
      drift_ += 2.0 * moved;
      mover_drift_ += moved;
      gap_drift_ += moved;
    } else {  // unknown: check
      drift_ = skin_ + 1;
      movers_valid_ = false;
    }
    if (drift_ > skin_) {
      if (!movers_valid_ || mover_drift_ > 0.25 * skin_) drift_ = scan_displacements(b);
      // (a mover and an unlisted particle at gap_ from each other at the last check: each has moved
      // gap_drift_ at most since, so they come closer by 2 gap_drift_ at most)
      if (drift_ > skin_ && (!movers_valid_ || gap_ < 0 || 2.0 * gap_drift_ > gap_)) {
        if (movers_valid_) {
          ++mover_checks_;
          gap_ = mover_gap(b);
          gap_drift_ = 0;
        }
        rebuild = !movers_valid_ || gap_ < 0;
      }
    }
  }
  if (rebuild) {
    build(b);
    // (bonds a kernel broke before this call, still in its log: the new list has them as pairs)
    b.tiles.broken_log.clear();
  }
}

bool ShortRangeContact::listed(const PdBody& b, uint32_t i, uint32_t j) const {
  if (std::binary_search(nbr_.begin() + offset_[i], nbr_.begin() + offset_[i + 1], j)) return true;  // (rows ascend)
  if (std::binary_search(broken_since_build_.begin(), broken_since_build_.end(),
                         std::pair{std::min(i, j), std::max(i, j)}))
    return true;
  if (near_.empty()) return false;
  double dx = b.X[0][j] - b.X[0][i], dy = b.X[1][j] - b.X[1][i], dz = b.X[2][j] - b.X[2][i];
  minimum_image(b, dx, dy, dz);
  if (dx * dx + dy * dy + dz * dz > bonded_reach_ * bonded_reach_) return false;  // (not a near bond)
  bool bonded = false;
  for_each_near_bond(b, i, [&](uint32_t k) { bonded = bonded || b.partner(i, k) == j; });
  return bonded;
}

double ShortRangeContact::mover_gap(const PdBody& b) const {
  // A particle that is not a mover lies within skin / 2 of its place at the build; one that lies
  // within distance + skin / 2 of a mover's present place lay, at the build, in one of the cells
  // around the mover's cell (cells are at least distance + skin wide). The others are farther.
  const double cap = 0.5 * skin_,
               reach2 = (distance_ + cap) * (distance_ + cap);  // (the largest of the pairs' distances)
  double gap = cap;
  auto test = [&](uint32_t i, uint32_t j) {
    double dx, dy, dz;
    const double r2 = separation(b, i, j, dx, dy, dz);
    if (r2 < reach2 && !listed(b, i, j)) gap = std::min(gap, std::sqrt(r2) - distance_);
  };
  size_t ranges[2 * 27];
  for (size_t a = 0; a < movers_.size() && gap >= 0; ++a) {
    const uint32_t i = movers_[a];
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) c[d] = cell_of(wrapped(b, d, b.X[d][i] + b.u[d][i]), d);
    const size_t nr = cell_ranges(b, c, ranges);
    for (size_t r = 0; r < nr; r += 2)
      for (size_t p = ranges[r]; p < ranges[r + 1]; ++p)
        if (scratch_.order[p] != i) test(i, scratch_.order[p]);
    for (size_t m = a + 1; m < movers_.size(); ++m) test(i, movers_[m]);  // (movers may be far from their cells)
  }
  return gap;
}

void ShortRangeContact::take_broken(PdBody& b) {
  if (bonded_by_kernel_ && !b.tiles.broken_log.empty()) {
    // the kernel's bonds broken in this step leave it: the list takes the pairs until the next build
    const size_t old = broken_since_build_.size();
    broken_since_build_.insert(broken_since_build_.end(), b.tiles.broken_log.begin(), b.tiles.broken_log.end());
    std::inplace_merge(broken_since_build_.begin(), broken_since_build_.begin() + static_cast<std::ptrdiff_t>(old),
                       broken_since_build_.end());
  }
  b.tiles.broken_log.clear();
}

void ShortRangeContact::add_broken_pairs(PdBody& b, size_t lo, size_t hi) const {
  // bonds broken since the build: both ends, in pair order (few)
  const auto first = std::lower_bound(broken_since_build_.begin(), broken_since_build_.end(),
                                      std::pair{static_cast<uint32_t>(lo), uint32_t(0)});
  for (auto it = first; it != broken_since_build_.end() && it->first < hi; ++it) {
    const auto [i, j] = *it;
    double dx, dy, dz;
    const double fm = pair_force(b, i, j, pair_distance(b, i, j), dx, dy, dz);
    if (fm == 0) continue;
    b.f[0][i] += fm * dx;
    b.f[1][i] += fm * dy;
    b.f[2][i] += fm * dz;
    b.f[0][j] -= fm * dx;
    b.f[1][j] -= fm * dy;
    b.f[2][j] -= fm * dz;
  }
}

void ShortRangeContact::compute(PdBody& b, double moved) {
  prepare(b, moved);
  // (the integrator's partition, PdBody::thread_share, so each thread reads the positions its core
  // holds; blocks dealt out in turn were slower, docs/performance.md)
#pragma omp parallel
  {
    const auto [lo, hi] =
        b.thread_share(static_cast<size_t>(omp_get_thread_num()), static_cast<size_t>(omp_get_num_threads()));
    add_rows(b, lo, hi);
  }
  take_broken(b);
  add_broken_pairs(b);
}

double ShortRangeContact::energy(const PdBody& b, bool bonded_pairs) const {
  if (offset_.size() != b.n + 1) return 0;
  auto pair_energy = [&](uint32_t i, uint32_t j, double d0) {  // 1/2 k (d0 - r)^2 below d0
    double dx, dy, dz;
    const double r = std::sqrt(separation(b, i, j, dx, dy, dz));
    if (r >= d0) return 0.0;
    return LinearRepulsion::energy(stiffness(b, i, j), d0, r);
  };
  const BondedContact bonded_contact = bonded();
  double e = deterministic_sum(b.n, [&](size_t i) {
    double ei = 0;
    for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p)
      ei += 0.5 * pair_energy(static_cast<uint32_t>(i), nbr_[p], lammps_ ? dist_[p] : distance_);  // half at each end
    if (bonded_by_kernel_ && bonded_pairs)  // the intact bonded pairs whose repulsion the bond kernel applies
      for_each_near_bond(b, i, [&](uint32_t k) {
        ei += 0.5 *
              pair_energy(static_cast<uint32_t>(i), b.partner(i, k), bonded_contact.of(b.stencil[b.bond_code[k]].r0));
      });
    return ei;
  });
  for (const auto& [i, j] : broken_since_build_) e += pair_energy(i, j, pair_distance(b, i, j));
  return e;
}

}  // namespace pdlee

namespace pdlee {

void ShortRangeContact::state(StateArchive& a) {
  a.tag("short_range_contact");
  a(near_, near_flag_, tiles_generation_, broken_since_build_, offset_, nbr_, dist_);
  a(u_at_build_, drift_, grid_lo_, grid_width_, grid_n_, movers_, movers_valid_, mover_drift_, gap_, gap_drift_);
  a(scans_, mover_checks_, rebuilds_);
  // the build's cell order, which mover_gap reads between builds
  a(scratch_.head, scratch_.order);
}

}  // namespace pdlee
