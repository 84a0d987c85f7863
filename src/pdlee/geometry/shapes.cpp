#include "pdlee/geometry/shapes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pdlee {

using ST = ShapeSpec::Type;

double leading_edge_depth(const ShapeSpec& s, double x, double y, double* nx, double* ny) {
  // Outer surface y = h - x^2/(2R). Minimise (t-x)^2 + (f(t)-y)^2 over t by Newton on the
  // cubic derivative, started from t = x (converges: the function is convex near the answer).
  const double R = s.apex_radius, h = s.apex_height;
  auto f = [&](double t) { return h - t * t / (2 * R); };
  double t = x;
  for (int it = 0; it < 50; ++it) {
    double ft = f(t), fp = -t / R;
    double g = (t - x) + (ft - y) * fp;  // half derivative of the squared distance
    double gp = 1 + fp * fp + (ft - y) * (-1 / R);
    if (gp <= 0) gp = 1 + fp * fp;  // keep stepping downhill far from the curve
    double dt = g / gp;
    t -= dt;
    if (std::abs(dt) < 1e-15 * (1 + std::abs(t))) break;
  }
  double dx = x - t, dy = y - f(t);
  double d = std::sqrt(dx * dx + dy * dy);
  // outward normal of the curve at t: (t/R, 1)/|.|
  double ox = t / R, oy = 1.0, on = std::sqrt(ox * ox + oy * oy);
  ox /= on;
  oy /= on;
  if (nx) *nx = ox;
  if (ny) *ny = oy;
  double sign = (dx * ox + dy * oy) > 0 ? -1.0 : 1.0;  // positive inside (below the curve)
  return sign * d;
}

double surface_depth(const ShapeSpec& s, Vec3 p) {
  switch (s.type) {
    case ST::Box:
    case ST::HalfSpaceBlock: {
      double top = -std::numeric_limits<double>::infinity();
      for (int c = 0; c < 8; ++c) {
        Vec3 corner{(c & 1) ? s.max.x : s.min.x, (c & 2) ? s.max.y : s.min.y, (c & 4) ? s.max.z : s.min.z};
        top = std::max(top, dot(corner, s.normal));
      }
      return top - dot(p, s.normal);
    }
    case ST::Sphere: return s.radius - norm(p - s.center);
    case ST::Cylinder: {
      Vec3 r = p - s.center;
      r[s.axis] = 0;
      return s.radius - norm(r);
    }
    case ST::LeadingEdge: return leading_edge_depth(s, p.x, p.y);
  }
  return 0;
}

bool inside_shape(const ShapeSpec& s, Vec3 p, double tol) {
  switch (s.type) {
    case ST::Box:
    case ST::HalfSpaceBlock:
      return p.x >= s.min.x - tol && p.x <= s.max.x + tol && p.y >= s.min.y - tol && p.y <= s.max.y + tol &&
             p.z >= s.min.z - tol && p.z <= s.max.z + tol;
    case ST::Sphere: return norm(p - s.center) <= s.radius + tol;
    case ST::Cylinder: {
      Vec3 r = p - s.center;
      double a = r[s.axis];
      r[s.axis] = 0;
      return norm(r) <= s.radius + tol && a >= -tol && a <= s.height + tol;
    }
    case ST::LeadingEdge: {
      if (std::abs(p.x) > s.half_width + tol || p.y < s.y_min - tol || p.z < -tol || p.z > s.length + tol) return false;
      double d = leading_edge_depth(s, p.x, p.y);
      return d >= -tol && d <= s.thickness + tol;
    }
  }
  return false;
}

std::vector<SurfaceFace> surface_faces_at(const ShapeSpec& s, Vec3 p, double tol) {
  std::vector<SurfaceFace> faces;
  const char* axis_name[] = {"x", "y", "z"};
  auto unit = [](int a, double sign) {
    Vec3 e{0, 0, 0};
    e[a] = sign;
    return e;
  };
  switch (s.type) {
    case ST::Box:
    case ST::HalfSpaceBlock:
      // (a half_space_block is the same box; its `normal` only says where its layers start)
      for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
          const double bound = side ? s.max[a] : s.min[a];
          if (std::abs(p[a] - bound) > tol) continue;
          bool within = true;
          for (int b = 0; b < 3; ++b)
            if (b != a && (p[b] < s.min[b] - tol || p[b] > s.max[b] + tol)) within = false;
          if (!within) continue;
          Vec3 q = p;
          q[a] = bound;
          faces.push_back({fmt::format("the face {} = {}.{}", axis_name[a], side ? "max" : "min", axis_name[a]),
                           unit(a, side ? 1.0 : -1.0), q});
        }
      break;
    case ST::Sphere: {
      const double r = norm(p - s.center);
      if (r > 0 && std::abs(r - s.radius) <= tol) {
        const Vec3 n = (1.0 / r) * (p - s.center);
        faces.push_back({"the sphere's surface", n, s.center + s.radius * n});
      }
      break;
    }
    case ST::Cylinder: {
      Vec3 radial = p - s.center;
      const double along = radial[s.axis];
      radial[s.axis] = 0;
      const double r = norm(radial);
      if (r > 0 && std::abs(r - s.radius) <= tol && along >= -tol && along <= s.height + tol) {
        const Vec3 n = (1.0 / r) * radial;
        faces.push_back({"the curved surface", n, p + (s.radius - r) * n});
      }
      for (int end = 0; end < 2; ++end) {
        const double at = end ? s.height : 0.0;
        if (std::abs(along - at) > tol || r > s.radius + tol) continue;
        Vec3 q = p;
        q[s.axis] = s.center[s.axis] + at;
        faces.push_back(
            {end ? "the end face at center + height" : "the base face at center", unit(s.axis, end ? 1.0 : -1.0), q});
      }
      break;
    }
    case ST::LeadingEdge: {
      if (!inside_shape(s, p, tol)) break;
      double nx = 0, ny = 0;
      const double d = leading_edge_depth(s, p.x, p.y, &nx, &ny);
      const Vec3 n{nx, ny, 0};  // the parabola's outward normal at the closest point (also the inner surface's)
      if (std::abs(d) <= tol) faces.push_back({"the outer surface", n, p + d * n});
      if (std::abs(d - s.thickness) <= tol) faces.push_back({"the inner surface", -1.0 * n, p + (d - s.thickness) * n});
      struct Plane {
        int axis;
        double at, sign;
        const char* name;
      };
      const Plane planes[] = {{2, 0.0, -1, "the end face z = 0"},
                              {2, s.length, 1, "the end face z = length"},
                              {0, -s.half_width, -1, "the side cut x = -half_width"},
                              {0, s.half_width, 1, "the side cut x = half_width"},
                              {1, s.y_min, -1, "the bottom cut y = y_min"}};
      for (const auto& pl : planes) {
        if (std::abs(p[pl.axis] - pl.at) > tol) continue;
        Vec3 q = p;
        q[pl.axis] = pl.at;
        faces.push_back({pl.name, unit(pl.axis, pl.sign), q});
      }
      break;
    }
  }
  return faces;
}

void shape_bounding_box(const ShapeSpec& s, Vec3& lo, Vec3& hi) {
  switch (s.type) {
    case ST::Box:
    case ST::HalfSpaceBlock:
      lo = s.min;
      hi = s.max;
      return;
    case ST::Sphere:
      lo = s.center - Vec3{s.radius, s.radius, s.radius};
      hi = s.center + Vec3{s.radius, s.radius, s.radius};
      return;
    case ST::Cylinder:
      lo = s.center - Vec3{s.radius, s.radius, s.radius};
      hi = s.center + Vec3{s.radius, s.radius, s.radius};
      lo[s.axis] = s.center[s.axis];
      hi[s.axis] = s.center[s.axis] + s.height;
      return;
    case ST::LeadingEdge:
      lo = {-s.half_width, s.y_min, 0};
      hi = {s.half_width, s.apex_height, s.length};
      return;
  }
}

LatticeBox lattice_box(const ShapeSpec& s, double dx, const std::optional<Vec3>& lattice_origin) {
  LatticeBox B;
  shape_bounding_box(s, B.lo, B.hi);
  for (int d = 0; d < 3; ++d) {
    if (lattice_origin) {
      // Points at origin + i dx for every i whose point lies in the box, boundary included.
      const double o = (*lattice_origin)[d], tol = kBoundaryTolerance * dx;
      const double i0 = std::ceil((B.lo[d] - tol - o) / dx), i1 = std::floor((B.hi[d] + tol - o) / dx);
      B.cells[d] = std::max(1.0, i1 - i0 + 1);
      B.origin[d] = o + i0 * dx;
    } else {
      B.cells[d] = std::max(1.0, std::floor((B.hi[d] - B.lo[d]) / dx + 0.5));
      B.origin[d] = 0.5 * (B.lo[d] + B.hi[d]) - 0.5 * (B.cells[d] - 1) * dx;
    }
  }
  return B;
}

// Particles are numbered with the lattice axis of the longest runs of inside cells fastest (x for a
// box; z, the span, for the leading-edge shell, whose x-rows cross the curved laminate in short
// pieces). Neighbours along that axis are then consecutive in memory, which the tiled bond kernel
// needs (pd/kernels.cpp): x-fastest, the shell's tiles covered 13% of the particles.
void order_along_longest_runs(LatticeFill& L) {
  const size_t nx = L.dims[0], ny = L.dims[1], nz = L.dims[2];
  if (double(nx) * ny * nz > 4e8) return;  // the bitmap would be large; keep x fastest
  std::vector<bool> inside(nx * ny * nz, false);
  auto at = [&](size_t i, size_t j, size_t k) { return (k * ny + j) * nx + i; };
  for (const auto& c : L.cell) inside[at(c[0], c[1], c[2])] = true;
  std::array<size_t, 3> starts{0, 0, 0};  // cells whose predecessor along the axis is outside
  for (const auto& c : L.cell) {
    starts[0] += c[0] == 0 || !inside[at(c[0] - 1, c[1], c[2])];
    starts[1] += c[1] == 0 || !inside[at(c[0], c[1] - 1, c[2])];
    starts[2] += c[2] == 0 || !inside[at(c[0], c[1], c[2] - 1)];
  }
  int fast = 0;
  for (int d = 1; d < 3; ++d)
    if (starts[d] < starts[fast]) fast = d;
  if (fast == 0) return;                        // already in this order
  const int slow = fast == 2 ? 1 : 2, mid = 0;  // fast = y: z, x, y; fast = z: y, x, z
  std::vector<size_t> perm(L.cell.size());
  for (size_t p = 0; p < perm.size(); ++p) perm[p] = p;
  std::sort(perm.begin(), perm.end(), [&](size_t a, size_t b) {
    const auto &ca = L.cell[a], &cb = L.cell[b];
    if (ca[slow] != cb[slow]) return ca[slow] < cb[slow];
    if (ca[mid] != cb[mid]) return ca[mid] < cb[mid];
    return ca[fast] < cb[fast];
  });
  std::vector<std::array<int32_t, 3>> cell(perm.size());
  std::vector<double> depth(perm.size());
  for (size_t p = 0; p < perm.size(); ++p) {
    cell[p] = L.cell[perm[p]];
    depth[p] = L.depth[perm[p]];
  }
  L.cell = std::move(cell);
  L.depth = std::move(depth);
}

namespace {

// The lattice of the shape's bounding box (checked for size), and f(i, j, k, p) for each of its
// points inside the shape, in the fill's order.
template <class F>
void for_each_lattice_point(const TargetSpec& t, const SourceLocation& where, LatticeFill& L, F&& f, int every_k = 1) {
  const double dx = t.spacing;
  const LatticeBox B = lattice_box(t.shape, dx, t.lattice_origin);
  for (int d = 0; d < 3; ++d) {
    if (B.cells[d] > 1e5)
      throw InputError(
          where, "target.spacing",
          fmt::format("{:g} lattice cells along one axis: the spacing is too small for the shape", B.cells[d]));
    L.dims[d] = static_cast<int>(B.cells[d]);
  }
  L.origin = B.origin;
  double cells = double(L.dims[0]) * L.dims[1] * L.dims[2];
  if (cells > 2e9) throw InputError(where, "target.spacing", "more than 2e9 lattice cells in the bounding box");
  for (int k = 0; k < L.dims[2]; k += every_k)
    for (int j = 0; j < L.dims[1]; ++j)
      for (int i = 0; i < L.dims[0]; ++i) {
        Vec3 p = L.origin + dx * Vec3{double(i), double(j), double(k)};
        if (inside_shape(t.shape, p, t.lattice_origin ? kBoundaryTolerance * dx : 0.0)) f(i, j, k, p);
      }
}

}  // namespace

size_t estimate_lattice_points(const TargetSpec& t, const SourceLocation& where) {
  // every plane of a box up to 2e7 cells, else a sample of evenly spaced planes (the counts of the
  // others taken as their mean: an estimate within a few per cent for the shapes pdlee fills)
  const LatticeBox B = lattice_box(t.shape, t.spacing, t.lattice_origin);
  const double cells = B.cells[0] * B.cells[1] * B.cells[2];
  const int every = static_cast<int>(std::clamp(std::ceil(cells / 2e7), 1.0, std::max(1.0, B.cells[2] / 16)));
  LatticeFill L;
  size_t n = 0;
  for_each_lattice_point(
      t, where, L, [&](int, int, int, Vec3) { ++n; }, every);
  const int planes = (L.dims[2] + every - 1) / every;
  return static_cast<size_t>(double(n) * L.dims[2] / planes);
}

LatticeFill fill_lattice(const TargetSpec& t, const SourceLocation& where) {
  LatticeFill L;
  for_each_lattice_point(t, where, L, [&](int i, int j, int k, Vec3 p) {
    L.cell.push_back({i, j, k});
    L.depth.push_back(surface_depth(t.shape, p));
  });
  if (L.cell.empty())
    throw InputError(where, "target.shape",
                     "the shape contains no lattice points: it is empty or smaller than the spacing");
  if (L.cell.size() > 0xFFFFFFF0u) throw InputError(where, "target.spacing", "more than 4e9 particles");
  order_along_longest_runs(L);
  return L;
}

int layer_at_depth(const std::vector<LayerSpec>& layers, double depth) {
  double acc = 0;
  for (size_t l = 0; l < layers.size(); ++l) {
    acc += layers[l].thickness;
    if (depth < acc) return static_cast<int>(l);
  }
  return static_cast<int>(layers.size()) - 1;
}

}  // namespace pdlee
