#include "pdlee/dem/aim.hpp"

#include <cmath>
#include <vector>

namespace pdlee {

std::optional<Touch> first_touch(const PdBody& b, Vec3 c0, Vec3 d, double rs) {
  const double reach = rs + 0.5 * b.spacing;
  std::vector<std::pair<double, uint32_t>> hits;
  double tmin = 1e300;
  for (size_t i = 0; i < b.n; ++i) {
    const Vec3 w = b.position(i) - c0;
    const double along = dot(w, d), perp2 = dot(w, w) - along * along;
    if (perp2 >= reach * reach) continue;
    const double t = along - std::sqrt(reach * reach - perp2);  // |c0 + t d - x_i| = reach
    hits.emplace_back(t, static_cast<uint32_t>(i));
    tmin = std::min(tmin, t);
  }
  if (hits.empty()) return std::nullopt;
  // On a lattice several particles are often touched at once (a grain on the apex meets four):
  // the contact point is the mean of theirs, as a step with contact would see it.
  Touch r;
  r.t = tmin;
  r.centre = c0 + tmin * d;
  int count = 0;
  for (const auto& [t, i] : hits) {
    if (t > tmin + 1e-6 * b.spacing) continue;  // exact ties (symmetric places) only
    if (count == 0) r.particle = i;
    r.point += r.centre + rs * normalized(b.position(i) - r.centre);
    ++count;
  }
  r.point = (1.0 / count) * r.point;
  return r;
}

std::optional<AimedStart> aim_start(const ShapeSpec& sh, const AimSpec& a, double rs) {
  // Aim point on the outer parabola y = h - x^2/(2R): arc length `offset` from the apex across
  // the blade, or along z; n = outward normal, t = the tangent in the plane of impact.
  const double R = sh.apex_radius, h = sh.apex_height, zm = 0.5 * sh.length;
  Vec3 p{0, h, zm}, n{0, 1, 0}, t{a.across ? 1.0 : 0.0, 0, a.across ? 0.0 : 1.0};
  if (a.across) {
    auto arc = [&](double x) { return 0.5 * x * std::sqrt(1 + x * x / (R * R)) + 0.5 * R * std::asinh(x / R); };
    double x = a.offset;
    for (int it = 0; it < 60; ++it) x -= (arc(x) - a.offset) / std::sqrt(1 + x * x / (R * R));
    p = {x, h - x * x / (2 * R), zm};
    n = normalized(Vec3{x / R, 1, 0});
    t = normalized(Vec3{1, -x / R, 0});
    if (std::abs(x) > sh.half_width) return std::nullopt;
  } else {
    p.z += a.offset;
    if (p.z < 0 || p.z > sh.length) return std::nullopt;
  }
  return aim_start(SurfaceAim{p, n, t, a.speed, a.angle, a.gap, a.launch_time}, rs);
}

AimedStart aim_start(const SurfaceAim& a, double rs) {
  const Vec3 p = a.point, n = a.normal, t = a.direction;
  const Vec3 d = -std::sin(a.angle) * n + std::cos(a.angle) * t;  // unit direction of flight
  // centre when it touches p (a convex or flat surface: p is touched first)
  const Vec3 c_contact = p + rs * n;
  return AimedStart{c_contact - (a.gap / std::sin(a.angle) + a.speed * a.launch_time) * d, a.speed * d, p, n};
}

Vec3 default_aim_direction(Vec3 n) {
  const Vec3 e = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(e - dot(e, n) * n);
}

std::optional<AimResult> aim_at(const PdBody& b, Vec3 p, Vec3 n, Vec3 d, double rs) {
  // Only particles near the aim point can be touched first by a line passing near it.
  const double back = 4 * (rs + b.spacing), keep = back + 2 * rs + 4 * b.spacing;
  PdBody near;
  near.spacing = b.spacing;
  for (int a = 0; a < 3; ++a) {
    near.X[a].clear();
    near.u[a].clear();
  }
  for (size_t i = 0; i < b.n; ++i) {
    const Vec3 x = b.position(i);
    if (norm(x - p) > keep) continue;
    for (int a = 0; a < 3; ++a) {
      near.X[a].push_back(x[a]);
      near.u[a].push_back(0.0);
    }
  }
  near.n = near.X[0].size();
  const Vec3 c_analytic = p + rs * n - back * d;
  // Two directions normal to d span the possible lines.
  const Vec3 e1 = normalized(std::abs(d.x) < 0.9 ? cross(d, Vec3{1, 0, 0}) : cross(d, Vec3{0, 1, 0})),
             e2 = cross(d, e1);
  std::optional<AimResult> best;
  Vec3 best_c0 = c_analytic;
  auto consider = [&](Vec3 c0) {
    const auto tc = first_touch(near, c0, d, rs);
    if (!tc) return;
    const double miss = norm(tc->point - p);
    if (!best || miss < best->miss) {
      best = AimResult{tc->centre, tc->point, miss};
      best_c0 = c0;
    }
  };
  // On a staircase surface (the lattice under a curved one) the touch jumps from corner to corner
  // as the line moves: search the offsets on a grid first, then refine around the best.
  const int m = 24;
  const double span = 2.0 * b.spacing;
  for (int a = -m; a <= m; ++a)
    for (int c = -m; c <= m; ++c) consider(c_analytic + (span * a / m) * e1 + (span * c / m) * e2);
  double h = span / m;
  for (int level = 0; level < 12 && best; ++level, h *= 0.5) {
    const Vec3 c = best_c0;
    for (int a = -2; a <= 2; ++a)
      for (int q = -2; q <= 2; ++q) consider(c + (h * a) * e1 + (h * q) * e2);
  }
  return best;
}

}  // namespace pdlee
