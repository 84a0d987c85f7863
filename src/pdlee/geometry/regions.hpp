#pragma once
// Regions select particles for boundary conditions, initial fields and reports.
#include <cstdint>
#include <vector>

#include "pdlee/pd/body.hpp"

namespace pdlee {

// The region test on raw particle data (usable before the body exists).
bool region_contains(const RegionSpec& r, Vec3 reference_position, double depth, int layer, int material,
                     const Scenario& sc);
// Is a lattice point at x (inward depth `depth`) inside one of target.remove? Its layer and material
// follow from the depth, as build_body assigns them.
bool removed_by_target(const Scenario& sc, Vec3 x, double depth);
bool in_region(const RegionSpec& r, const PdBody& b, size_t i, const Scenario& sc);
std::vector<uint32_t> select_region(const RegionSpec& r, const PdBody& b, const Scenario& sc);

}  // namespace pdlee
