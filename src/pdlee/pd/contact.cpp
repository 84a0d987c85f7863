#include "pdlee/pd/contact.hpp"

#include <algorithm>
#include <cmath>

#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

bool ShortRangeContact::needs_rebuild(const PdBody& b) const {
  if (offset_.size() != b.n + 1) return true;
  const double lim2 = 0.25 * skin_ * skin_;
  int any = 0;
#pragma omp parallel for reduction(| : any)
  for (size_t i = 0; i < b.n; ++i) {
    const double dx = b.u[0][i] - u_at_build_[0][i], dy = b.u[1][i] - u_at_build_[1][i], dz = b.u[2][i] - u_at_build_[2][i];
    if (dx * dx + dy * dy + dz * dz > lim2) any = 1;
  }
  return any != 0;
}

void ShortRangeContact::build(const PdBody& b) {
  ++rebuilds_;
  const double cut = distance_ + skin_;
  // Cell list over the current positions' bounding box (or the periodic box).
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  std::vector<Vec3> x(b.n);
  for (size_t i = 0; i < b.n; ++i) {
    x[i] = b.position(i);
    for (int d = 0; d < 3; ++d) {
      if (b.periodic[d]) {
        const double L = b.dims[d] * b.spacing, o = b.origin[d] - 0.5 * b.spacing;
        x[i][d] = o + std::fmod(std::fmod(x[i][d] - o, L) + L, L);
      }
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
  }
  std::array<int, 3> nc;
  for (int d = 0; d < 3; ++d) {
    if (b.periodic[d]) {
      lo[d] = b.origin[d] - 0.5 * b.spacing;
      hi[d] = lo[d] + b.dims[d] * b.spacing;
      nc[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / cut)));
    } else {
      nc[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / cut)) + 1);
      nc[d] = std::min(nc[d], 1 << 20);
    }
  }
  auto cell_of = [&](const Vec3& p, int d) {
    const double w = b.periodic[d] ? (hi[d] - lo[d]) / nc[d] : cut;
    return std::clamp(static_cast<int>(std::floor((p[d] - lo[d]) / w)), 0, nc[d] - 1);
  };
  const size_t ncell = size_t(nc[0]) * nc[1] * nc[2];
  std::vector<uint32_t> head(ncell + 1, 0), order(b.n);
  std::vector<size_t> cid(b.n);
  for (size_t i = 0; i < b.n; ++i) {
    cid[i] = (size_t(cell_of(x[i], 2)) * nc[1] + cell_of(x[i], 1)) * nc[0] + cell_of(x[i], 0);
    ++head[cid[i] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) head[c + 1] += head[c];
  {
    std::vector<uint32_t> fill(head.begin(), head.end() - 1);
    for (size_t i = 0; i < b.n; ++i) order[fill[cid[i]]++] = static_cast<uint32_t>(i);
  }
  const double cut2 = cut * cut;
  // Two passes over the same candidates, counting then filling the CSR rows in place (no per-row
  // allocations: a rebuild is frequent where fragments fly).
  auto visit = [&](size_t i, auto&& take) {
    int c[3] = {cell_of(x[i], 0), cell_of(x[i], 1), cell_of(x[i], 2)};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool ok = true;
          for (int d = 0; d < 3; ++d) {
            if (q[d] < 0 || q[d] >= nc[d]) {
              if (!b.periodic[d]) { ok = false; break; }
              q[d] = (q[d] + nc[d]) % nc[d];
            }
          }
          if (!ok) continue;
          const size_t cc = (size_t(q[2]) * nc[1] + q[1]) * nc[0] + q[0];
          for (uint32_t p = head[cc]; p < head[cc + 1]; ++p) {
            const uint32_t j = order[p];
            if (j == i) continue;
            double ddx = x[j].x - x[i].x, ddy = x[j].y - x[i].y, ddz = x[j].z - x[i].z;
            minimum_image(b, ddx, ddy, ddz);
            if (ddx * ddx + ddy * ddy + ddz * ddz <= cut2) take(j);
          }
        }
  };
  offset_.assign(b.n + 1, 0);
#pragma omp parallel for schedule(dynamic, 1024)
  for (size_t i = 0; i < b.n; ++i) {
    uint32_t count = 0;
    visit(i, [&](uint32_t) { ++count; });
    offset_[i + 1] = count;
  }
  for (size_t i = 0; i < b.n; ++i) offset_[i + 1] += offset_[i];
  nbr_.resize(offset_[b.n]);
  dist_.resize(offset_[b.n]);
#pragma omp parallel for schedule(dynamic, 1024)
  for (size_t i = 0; i < b.n; ++i) {
    uint32_t* row = nbr_.data() + offset_[i];
    uint32_t len = 0;
    visit(i, [&](uint32_t j) { row[len++] = j; });
    std::sort(row, row + len);
    // small periodic boxes revisit cells: drop repeats (the row keeps its slots, marked by i itself)
    uint32_t* end = std::unique(row, row + len);
    for (uint32_t* p = end; p < row + len; ++p) *p = static_cast<uint32_t>(i);
    // the contact distance of each pair, from the reference positions: computed once per build
    for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p) dist_[p] = nbr_[p] == i ? 0.0 : pair_distance(b, i, nbr_[p]);
  }
  for (int d = 0; d < 3; ++d) u_at_build_[d] = b.u[d];
}

double ShortRangeContact::pair_distance(const PdBody& b, size_t i, size_t j) const {
  if (!lammps_) return distance_;
  double dx = b.X[0][j] - b.X[0][i], dy = b.X[1][j] - b.X[1][i], dz = b.X[2][j] - b.X[2][i];
  minimum_image(b, dx, dy, dz);
  return std::min(0.9 * std::sqrt(dx * dx + dy * dy + dz * dz), distance_);
}

void ShortRangeContact::compute(PdBody& b) {
  if (needs_rebuild(b)) build(b);
#pragma omp parallel for schedule(static, 256)
  for (size_t i = 0; i < b.n; ++i) {
    double ax = 0, ay = 0, az = 0;
    const BondParams* row = &b.pair[b.material[i] * b.nmat];
    for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p) {
      const uint32_t j = nbr_[p];
      double dx = (b.X[0][j] + b.u[0][j]) - (b.X[0][i] + b.u[0][i]);
      double dy = (b.X[1][j] + b.u[1][j]) - (b.X[1][i] + b.u[1][i]);
      double dz = (b.X[2][j] + b.u[2][j]) - (b.X[2][i] + b.u[2][i]);
      minimum_image(b, dx, dy, dz);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double d0 = dist_[p];
      if (r2 >= d0 * d0 || r2 == 0) continue;
      const double r = std::sqrt(r2);
      // Linear repulsion k (d - r) along the line of centres, k = factor * c V_i V_j / delta.
      const double k = row[b.material[j]].contact_k * b.volume[i] * b.volume[j];
      const double fm = -k * (d0 - r) / r;
      ax += fm * dx;
      ay += fm * dy;
      az += fm * dz;
    }
    b.f[0][i] += ax;
    b.f[1][i] += ay;
    b.f[2][i] += az;
  }
}

double ShortRangeContact::energy(const PdBody& b) const {
  if (offset_.size() != b.n + 1) return 0;
  return deterministic_sum(b.n, [&](size_t i) {
    double e = 0;
    for (uint32_t p = offset_[i]; p < offset_[i + 1]; ++p) {
      const uint32_t j = nbr_[p];
      const Vec3 d = b.position(j) - b.position(i);
      double dx = d.x, dy = d.y, dz = d.z;
      minimum_image(b, dx, dy, dz);
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double d0 = dist_[p];
      if (r >= d0) continue;
      const double k = b.params(b.material[i], b.material[j]).contact_k * b.volume[i] * b.volume[j];
      e += 0.25 * k * (d0 - r) * (d0 - r);  // half of the pair's 1/2 k (d-r)^2 at each end
    }
    return e;
  });
}

}  // namespace pdlee
