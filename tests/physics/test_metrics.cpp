// The per-interface and per-layer metrics of the time series (analysis/metrics.hpp) in closed form:
// a two-layer box, periodic across its interface plane, intact and split along the interface.
#include <gtest/gtest.h>
#include <omp.h>

#include <numeric>

#include "helpers.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/core/parallel.hpp"
#include "pdlee/pd/kernels.hpp"

using namespace pdlee;

namespace {

constexpr double kDx = 1e-3;
constexpr int kN = 8;  // cells per side

// gelcoat (top 4 mm, layers are measured down from +z) on csm, periodic in x and y: the interface
// is the whole plane z = 4 mm, kN x kN lattice columns, and no bond crossing it is cut by a side.
PdBody two_layer_box() {
  const std::string yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [{L}, {L}, {L}]}}
  spacing: {}
  horizon: 3.0001 dx
  periodic: [x, y]
  layers:
    - {{name: top, material: gelcoat, thickness: 4 mm}}
    - {{name: bottom, material: csm, thickness: 4 mm}}
time: {{end: 1e-6}}
)",
                                       test::kLaminateMaterials, kDx, fmt::arg("L", kN * kDx));
  return build_body(test::scenario(yaml));
}

std::vector<double> brute_layer_means(const PdBody& b, const std::vector<double>& damage) {
  std::vector<double> sum(b.layer_names.size(), 0.0), count(b.layer_names.size(), 0.0);
  for (size_t i = 0; i < b.n; ++i) {
    sum[b.layer[i]] += damage[i];
    count[b.layer[i]] += 1;
  }
  for (size_t l = 0; l < sum.size(); ++l) sum[l] /= count[l];
  return sum;
}

}  // namespace

TEST(Metrics, TheInterfacesAreThePairsOfMaterialsThatBond) {
  const PdBody b = two_layer_box();
  const BodyGroups g = body_groups(b);
  ASSERT_EQ(g.interface_names, std::vector<std::string>{"gelcoat_csm"});  // glass_epoxy is a material, not in the body
  EXPECT_EQ(g.layer_names, (std::vector<std::string>{"top", "bottom"}));
  EXPECT_EQ(g.layer_particles, (std::vector<uint64_t>{kN * kN * 4, kN * kN * 4}));
  // the 3.0001 dx stencil crosses a lattice plane 70 times per column (sum of n_z over n_z > 0)
  EXPECT_DOUBLE_EQ(g.cross_bonds_per_area, 70 / (kDx * kDx));
}

TEST(Metrics, AnIntactInterfaceHasNoDelaminatedArea) {
  const PdBody b = two_layer_box();
  const BodyGroups g = body_groups(b);
  const BrokenBonds r = count_broken_bonds(b, g);
  EXPECT_EQ(r.total, 0u);
  EXPECT_EQ(r.per_interface, std::vector<uint64_t>{0});
  EXPECT_EQ(delaminated_area(r.per_interface[0], g), 0.0);
  std::vector<double> damage;
  compute_damage(b, damage);
  EXPECT_EQ(layer_mean_damage(b, g, damage), (std::vector<double>{0.0, 0.0}));
}

TEST(Metrics, AFullySplitInterfaceGivesItsWholeArea) {
  PdBody b = two_layer_box();
  const BodyGroups g = body_groups(b);
  test::break_bonds(b, [&](size_t i, size_t j) { return b.material[i] != b.material[j]; });
  const BrokenBonds r = count_broken_bonds(b, g);
  // 70 bonds per column of the 8 x 8 interface, each counted from both ends
  EXPECT_EQ(r.per_interface, std::vector<uint64_t>{2 * 70 * kN * kN});
  EXPECT_EQ(r.total, r.per_interface[0]);  // no other bond broke
  EXPECT_NEAR(delaminated_area(r.per_interface[0], g), kN * kDx * kN * kDx, 1e-18);
  // Mirror symmetry about the interface: both layers lose the same share; each equals the plain mean.
  std::vector<double> damage;
  compute_damage(b, damage);
  const std::vector<double> mean = layer_mean_damage(b, g, damage), brute = brute_layer_means(b, damage);
  ASSERT_EQ(mean.size(), 2u);
  for (size_t l = 0; l < 2; ++l) EXPECT_NEAR(mean[l], brute[l], 1e-15);
  EXPECT_GT(mean[0], 0.1);
  EXPECT_NEAR(mean[0], mean[1], 1e-12);
}

TEST(Metrics, BondsBrokenInsideALayerAreNotDelamination) {
  PdBody b = two_layer_box();
  const BodyGroups g = body_groups(b);
  // a crack inside the top layer (z > 4 mm), along the plane z = 7 mm: no bond crossing it reaches z < 4 mm
  test::break_bonds(b, [&](size_t i, size_t j) { return (b.X[2][i] - 7e-3) * (b.X[2][j] - 7e-3) < 0; });
  const BrokenBonds r = count_broken_bonds(b, g);
  EXPECT_GT(r.total, 0u);
  EXPECT_EQ(r.per_interface, std::vector<uint64_t>{0});
  std::vector<double> damage;
  compute_damage(b, damage);
  const std::vector<double> mean = layer_mean_damage(b, g, damage);
  EXPECT_GT(mean[0], 0.0);
  EXPECT_EQ(mean[1], 0.0);  // the bottom layer's bonds reach z = 6.5 mm at most
}

TEST(Metrics, EveryBondBrokenIsDamageOneInEveryLayer) {
  PdBody b = two_layer_box();
  const BodyGroups g = body_groups(b);
  test::break_bonds(b, [](size_t, size_t) { return true; });
  std::vector<double> damage;
  compute_damage(b, damage);
  EXPECT_EQ(layer_mean_damage(b, g, damage), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(count_broken_bonds(b, g).total, b.bonds());
}

TEST(Metrics, GroupSumsHaveTheSameBitsForAnyThreadCount) {
  const size_t n = 50'001;  // several blocks, the last one short
  auto group = [](size_t i) { return (i * 7) % 5; };
  auto term = [](size_t i) { return 1.0 / (1.0 + double(i)); };
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<double> one = deterministic_group_sums(n, 5, group, term);
  for (int t : {2, 3, 5}) {
    omp_set_num_threads(t);
    EXPECT_EQ(deterministic_group_sums(n, 5, group, term), one) << t << " threads";
  }
  omp_set_num_threads(threads);
  double all = std::accumulate(one.begin(), one.end(), 0.0), direct = 0;
  for (size_t i = 0; i < n; ++i) direct += term(i);
  EXPECT_NEAR(all, direct, 1e-12 * direct);
  EXPECT_TRUE(deterministic_group_sums(n, 0, group, term).empty());
}
