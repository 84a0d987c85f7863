// Lattice fill of the shapes, layer depth along the leading edge's normal, regions.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cmath>
#include <numbers>

#include "pdlee/geometry/regions.hpp"
#include "pdlee/geometry/shapes.hpp"
#include "pdlee/pd/body.hpp"

using namespace pdlee;

namespace {

const char* kMat = "materials: {m: {density: 1000, youngs_modulus: 1 GPa, poisson_ratio: 0.25}}\n";

PdBody body(const std::string& target) {
  return build_body(load_scenario_text(fmt::format("{}target:\n{}\ntime: {{end: 1 us}}\n", kMat, target), "geo.yaml"));
}

}  // namespace

TEST(Geometry, BoxFillsExactlyAndBondsAre122InTheBulk) {
  PdBody b = body("  shape: {type: box, min: [0, 0, 0], max: [10 mm, 8 mm, 7 mm]}\n  spacing: 1 mm\n  material: m");
  EXPECT_EQ(b.n, 10u * 8u * 7u);
  // particle centres at half-cell offsets inside the box
  double lo = 1e9, hi = -1e9;
  for (size_t i = 0; i < b.n; ++i) {
    lo = std::min(lo, b.X[0][i]);
    hi = std::max(hi, b.X[0][i]);
  }
  EXPECT_NEAR(lo, 0.5e-3, 1e-12);
  EXPECT_NEAR(hi, 9.5e-3, 1e-12);
  size_t full = 0;
  for (size_t i = 0; i < b.n; ++i) full += (b.bond_offset[i + 1] - b.bond_offset[i]) == 122 ? 1 : 0;
  EXPECT_EQ(full, 4u * 2u * 1u);  // points at least 3 cells from every face: 4 x 2 x 1
}

TEST(Geometry, SphereAndCylinderVolumes) {
  // the lattice count approaches volume / dx^3; at R = 20 dx the surface error is about 3/R
  PdBody s = body("  shape: {type: sphere, center: [0, 0, 0], radius: 20 mm}\n  spacing: 1 mm\n  material: m");
  const double vs = 4.0 / 3.0 * std::numbers::pi * 20 * 20 * 20;
  EXPECT_NEAR(double(s.n) / vs, 1.0, 0.02);
  PdBody c = body(
      "  shape: {type: cylinder, center: [0, 0, 0], radius: 15 mm, height: 10 mm, axis: y}\n  spacing: 1 mm\n  "
      "material: m");
  const double vc = std::numbers::pi * 15 * 15 * 10;
  EXPECT_NEAR(double(c.n) / vc, 1.0, 0.02);
  for (size_t i = 0; i < c.n; ++i) {
    EXPECT_GE(c.X[1][i], 0.0);
    EXPECT_LE(c.X[1][i], 10e-3);
    EXPECT_LE(std::hypot(c.X[0][i], c.X[2][i]), 15e-3 + 1e-12);
  }
}

TEST(Geometry, LeadingEdgeDepthIsTheDistanceToTheParabola) {
  ShapeSpec sh;
  sh.type = ShapeSpec::Type::LeadingEdge;
  sh.apex_radius = 11.8e-3;
  sh.apex_height = 20e-3;
  // brute force: the smallest distance to densely sampled points of y = h - x^2/(2R)
  for (auto [x, y] : {std::pair{0.0, 15e-3}, {5e-3, 10e-3}, {-12e-3, 0.0}, {18e-3, -15e-3}, {3e-3, 19e-3}}) {
    double best = 1e9;
    for (int k = -400000; k <= 400000; ++k) {
      const double t = k * 1e-7;
      best = std::min(best, std::hypot(x - t, y - (sh.apex_height - t * t / (2 * sh.apex_radius))));
    }
    EXPECT_NEAR(leading_edge_depth(sh, x, y), best, 1e-9) << x << "," << y;
  }
  EXPECT_LT(leading_edge_depth(sh, 0, 21e-3), 0.0);  // outside (above the apex)
}

TEST(Geometry, LeadingEdgeShellOfSection51) {
  // section 5.1: 0.5 mm particles, four 2 mm layers; the paper has 157,160 particles (within 5%)
  PdBody b = build_body(load_scenario_text(fmt::format(R"({}
target:
  shape: {{type: leading_edge, apex_radius: 11.8 mm}}
  spacing: 0.5 mm
  layers: [{{material: m, thickness: 2 mm}}, {{material: m, thickness: 2 mm}}, {{material: m, thickness: 2 mm}}, {{material: m, thickness: 2 mm}}]
time: {{end: 1 us}}
)",
                                                       kMat),
                                           "le.yaml"));
  EXPECT_NEAR(double(b.n) / 157160.0, 1.0, 0.05);
  EXPECT_EQ(b.n, 157120u);  // regression: the shipped apex radius
  // every particle is within the 8 mm shell and within the section's box; layers follow depth
  std::array<size_t, 4> per{};
  for (size_t i = 0; i < b.n; ++i) {
    ASSERT_LE(std::abs(b.X[0][i]), 20e-3);
    ASSERT_GE(b.X[1][i], -20e-3);
    ASSERT_GE(b.depth[i], 0.0);
    ASSERT_LE(b.depth[i], 8e-3);
    ASSERT_EQ(b.layer[i], std::min(3, static_cast<int>(b.depth[i] / 2e-3)));
    ++per[b.layer[i]];
  }
  // four layers of similar size (the inner ones reach further down the legs: the outer surface
  // leaves the section through x = +-20 mm at y = 3 mm)
  for (size_t l : per) EXPECT_NEAR(double(l) / (double(b.n) / 4), 1.0, 0.15);
}

TEST(Geometry, RegionsSelectTheRightParticles) {
  auto sc = load_scenario_text(fmt::format(R"({}
target:
  shape: {{type: half_space_block, min: [0, 0, 0], max: [6 mm, 6 mm, 6 mm], normal: [0, 0, 1]}}
  spacing: 1 mm
  layers: [{{name: top, material: m, thickness: 2 mm}}, {{name: rest, material: m, thickness: 4 mm}}]
time: {{end: 1 us}}
)",
                                           kMat),
                               "r.yaml");
  PdBody b = build_body(sc);
  RegionSpec box;
  box.type = RegionSpec::Type::Box;
  box.min = {0, 0, 0};
  box.max = {6e-3, 6e-3, 1e-3};
  EXPECT_EQ(select_region(box, b, sc).size(), 36u);  // the bottom lattice plane
  RegionSpec half;
  half.type = RegionSpec::Type::HalfSpace;
  half.point = {3e-3, 0, 0};
  half.normal = {1, 0, 0};
  EXPECT_EQ(select_region(half, b, sc).size(), 108u);
  RegionSpec layer;
  layer.type = RegionSpec::Type::Layer;
  layer.layer = "top";
  EXPECT_EQ(select_region(layer, b, sc).size(), 72u);
  RegionSpec surf;
  surf.type = RegionSpec::Type::Surface;
  surf.depth = 1e-3;
  EXPECT_EQ(select_region(surf, b, sc).size(), 36u);  // depth 0.5 mm below the +z face
}

TEST(Geometry, PrecrackCutsExactlyTheCrossingBonds) {
  auto without = body("  shape: {type: box, min: [0, 0, 0], max: [8 mm, 8 mm, 8 mm]}\n  spacing: 1 mm\n  material: m");
  auto with = body(
      "  shape: {type: box, min: [0, 0, 0], max: [8 mm, 8 mm, 8 mm]}\n  spacing: 1 mm\n  material: m\n"
      "  precracks: [{normal: x, at: 4 mm, min: [0, -1 mm, -1 mm], max: [0, 9 mm, 9 mm]}]");
  // count the bonds of `without` whose segment crosses x = 4 mm: exactly those are missing
  size_t crossing = 0;
  for (size_t i = 0; i < without.n; ++i)
    for (uint32_t k = without.bond_offset[i]; k < without.bond_offset[i + 1]; ++k)
      crossing += ((without.X[0][i] < 4e-3) != (without.X[0][without.partner(i, k)] < 4e-3)) ? 1 : 0;
  EXPECT_GT(crossing, 0u);
  EXPECT_EQ(without.bonds() - with.bonds(), crossing);
}

TEST(Geometry, LatticeOriginReproducesLammpsExampleCounts) {
  // LAMMPS examples/peri/in.peri.pmb: `lattice sc 0.0005`, cylinder along y of radius 5 mm from
  // y = -5 mm to 0, horizon 0.0015001 m: 3,487 atoms and 335,966 directed bonds ("total # of bonds").
  PdBody b = body(
      "  shape: {type: cylinder, center: [0, -5 mm, 0], radius: 5 mm, height: 5 mm, axis: y}\n"
      "  spacing: 0.5 mm\n  lattice_origin: [0, 0, 0]\n  horizon: 1.5001 mm\n  material: m");
  EXPECT_EQ(b.n, 3487u);
  EXPECT_EQ(b.bonds(), 335966u);
  // points sit on whole multiples of the spacing, the boundary included
  for (size_t i = 0; i < b.n; ++i)
    for (int d = 0; d < 3; ++d) ASSERT_NEAR(b.X[d][i] / 0.5e-3, std::round(b.X[d][i] / 0.5e-3), 1e-9);
}
