#include "pdlee/geometry/regions.hpp"

#include "pdlee/geometry/shapes.hpp"

namespace pdlee {

bool region_contains(const RegionSpec& r, Vec3 p, double depth, int layer, int material, const Scenario& sc) {
  using T = RegionSpec::Type;
  switch (r.type) {
    case T::All: return true;
    case T::Box:
      return p.x >= r.min.x && p.x <= r.max.x && p.y >= r.min.y && p.y <= r.max.y && p.z >= r.min.z && p.z <= r.max.z;
    case T::Sphere: return norm(p - r.center) <= r.radius;
    case T::HalfSpace: return dot(p - r.point, r.normal) >= 0;
    case T::Material: return sc.materials[material].name == r.material;
    case T::Layer: {
      const auto& L = sc.target.layers;
      for (size_t l = 0; l < L.size(); ++l)
        if (L[l].name == r.layer || std::to_string(l) == r.layer) return layer == static_cast<int>(l);
      return false;
    }
    case T::Surface: return depth <= r.depth;
  }
  return false;
}

bool removed_by_target(const Scenario& sc, Vec3 x, double depth) {
  const TargetSpec& t = sc.target;
  const int lay = t.layers.empty() ? 0 : layer_at_depth(t.layers, depth);
  const int mat = sc.material_index(t.layers.empty() ? t.material : t.layers[lay].material);
  for (const auto& r : t.remove)
    if (region_contains(r, x, depth, lay, mat, sc)) return true;
  return false;
}

bool in_region(const RegionSpec& r, const PdBody& b, size_t i, const Scenario& sc) {
  // regions are defined on the reference configuration
  return region_contains(r, Vec3{b.X[0][i], b.X[1][i], b.X[2][i]}, b.depth[i], b.layer[i], b.material[i], sc);
}

std::vector<uint32_t> select_region(const RegionSpec& r, const PdBody& b, const Scenario& sc) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < b.n; ++i)
    if (in_region(r, b, i, sc)) out.push_back(static_cast<uint32_t>(i));
  return out;
}

}  // namespace pdlee
