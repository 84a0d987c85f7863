// The tiled bond kernels (each bond once, pd/bond_tiles.cpp) against the directed reference (each
// bond from both ends, row by row): same forces to rounding, the same bonds broken, the same
// released energy and LAMMPS s0, on bodies that exercise every path: interfaces between three
// materials, per-bond surface-correction factors, periodic wrap (gathered partners), short runs of
// a curved shape, and bonds broken before the tiles are built; the plastic law's set bit for bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "helpers.hpp"
#include "pdlee/pd/contact.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {
namespace {

// Three layers (3 mm gelcoat, 3 mm CSM, the rest glass/epoxy) in a box of nx x ny x nz cells of 1 mm.
// top goes at the top level (pd: ...), target_extra inside `target:` (indent two spaces). The layers
// are stacked along z, across the tiles' runs (each tile entry's lanes then join one material pair);
// across_runs stacks them along x, the runs' axis, so that an entry's lanes join different pairs.
std::string layered_box(const std::string& top = "", const std::string& target_extra = "", int nx = 11, int ny = 9,
                        int nz = 10, const std::string& materials = test::kLaminateMaterials,
                        bool across_runs = false) {
  return fmt::format(R"({}
target:
  shape: {{type: {}, min: [0, 0, 0], max: [{} mm, {} mm, {} mm]}}
  spacing: 1 mm
  horizon: 3.0001 mm
  layers: [{{material: gelcoat, thickness: 3 mm}}, {{material: csm, thickness: 3 mm}}, {{material: glass_epoxy, thickness: {} mm}}]
{}
{}
time: {{end: 1e-6}}
)",
                     materials, across_runs ? "half_space_block, normal: [1, 0, 0]" : "box", nx, ny, nz,
                     (across_runs ? nx : nz) - 6, target_extra, top);
}

double smallest_critical_stretch(const PdBody& b) {
  double sc = 1e300;
  for (size_t i = 0; i < b.n; ++i) sc = std::min(sc, b.params(b.material[i], b.material[i]).critical_stretch);
  return sc;
}

// Random displacements of amplitude a (some bonds pass their critical stretch) and a few bonds
// broken by hand, on both copies.
void shake(PdBody& b, std::mt19937& rng, double a) {
  std::uniform_real_distribution<double> U(-a, a);
  for (int d = 0; d < 3; ++d)
    for (auto& x : b.u[d]) x = U(rng);
}

void break_some_bonds(PdBody& b, std::mt19937& rng) {
  std::uniform_int_distribution<size_t> K(0, b.bonds() - 1);
  for (int r = 0; r < 200; ++r) {
    const size_t k = K(rng);
    size_t i = std::upper_bound(b.bond_offset.begin(), b.bond_offset.end(), uint32_t(k)) - b.bond_offset.begin() - 1;
    const uint32_t j = b.partner(i, k);
    b.bond_code[k] |= kBondBroken;
    for (uint32_t q = b.bond_offset[j]; q < b.bond_offset[j + 1]; ++q)
      if (b.partner(j, q) == i) b.bond_code[q] |= kBondBroken;
  }
  b.invalidate_tiles();
}

void expect_same_state(const PdBody& tiled, const PdBody& ref, const char* what) {
  double fmax = 0;
  for (int d = 0; d < 3; ++d)
    for (double v : ref.f[d]) fmax = std::max(fmax, std::abs(v));
  ASSERT_GT(fmax, 0.0) << what;
  for (int d = 0; d < 3; ++d) {
    double sum = 0, sum_abs = 0;
    for (size_t i = 0; i < ref.n; ++i) {
      ASSERT_NEAR(tiled.f[d][i], ref.f[d][i], 1e-12 * fmax) << what << ": particle " << i << " axis " << d;
      sum += tiled.f[d][i];
      sum_abs += std::abs(tiled.f[d][i]);
    }
    EXPECT_LE(std::abs(sum), 1e-13 * sum_abs) << what << ": each bond acts on both ends";
  }
  EXPECT_EQ(tiled.bond_code, ref.bond_code) << what << ": the same bonds broken";
  for (size_t i = 0; i < ref.n; ++i) {
    if (!ref.s0.empty()) {
      ASSERT_EQ(std::isfinite(tiled.s0[i]), std::isfinite(ref.s0[i])) << what << ": s0 of particle " << i;
    }
    ASSERT_NEAR(tiled.released_energy[i], ref.released_energy[i], 1e-12 * (1e-30 + std::abs(ref.released_energy[i])))
        << what;
    if (!ref.s0.empty() && std::isfinite(ref.s0[i])) {
      ASSERT_NEAR(tiled.s0[i], ref.s0[i], 1e-12 * std::abs(ref.s0[i])) << what << ": s0 of particle " << i;
    }
  }
}

// The tiled observers (b's tiles built) against the rows': bond energy, virial stress, von Mises and
// damage, to rounding; the tiles' damage goes to *damage when asked.
void expect_same_observers(const PdBody& b, Compression law, const std::string& what,
                           std::vector<double>* damage = nullptr) {
  // (without tiles observe_bonds falls back to the rows and would compare them with themselves)
  ASSERT_TRUE(b.tiles.built) << what;
  std::vector<double> d1, s1, v1, d2, s2, v2;
  const double e1 = observe_bonds(b, law, d1, s1, v1), e2 = observe_bonds_directed(b, law, d2, s2, v2);
  EXPECT_NEAR(e1, e2, 1e-12 * std::abs(e2)) << what << ": bond energy";
  double smax = 0;
  for (double v : s2) smax = std::max(smax, std::abs(v));
  for (size_t i = 0; i < b.n; ++i) {
    ASSERT_NEAR(d1[i], d2[i], 1e-13) << what << ": damage of " << i;
    ASSERT_NEAR(v1[i], v2[i], 1e-12 * smax) << what << ": von Mises of " << i;
  }
  for (size_t k = 0; k < s2.size(); ++k) ASSERT_NEAR(s1[k], s2[k], 1e-12 * smax) << what << ": stress component " << k;
  if (damage) *damage = d1;
}

// Three steps of random shaking from a body with hand-broken bonds: both kernels agree each step.
template <class Tiled, class Ref>
void compare(const std::string& yaml, Tiled tiled_kernel, Ref ref_kernel, const char* what, double amplitude = 1.2) {
  PdBody b = build_body(test::scenario(yaml));
  std::mt19937 rng(12345);
  break_some_bonds(b, rng);
  PdBody t = b, r = b;
  const double a = amplitude * smallest_critical_stretch(b) * b.spacing;
  uint64_t broken_t = 0, broken_r = 0;
  for (int step = 0; step < 3; ++step) {
    shake(t, rng, a);
    r.u = t.u;
    for (int d = 0; d < 3; ++d) {
      std::fill(t.f[d].begin(), t.f[d].end(), 0.0);
      std::fill(r.f[d].begin(), r.f[d].end(), 0.0);
    }
    broken_t += tiled_kernel(t, step);
    broken_r += ref_kernel(r, step);
    expect_same_state(t, r, what);
    EXPECT_EQ(broken_t, broken_r) << what;
  }
  EXPECT_GT(broken_r, 0u) << what << ": the shaking breaks bonds";
  EXPECT_TRUE(t.tiles.built);
}

TEST(BondTiles, MatchDirectedRowsAcrossInterfaces) {
  for (Compression law : {Compression::Elastic, Compression::Capped}) {
    compare(
        layered_box(), [&](PdBody& b, int) { return bond_forces(b, law); },
        [&](PdBody& b, int) { return bond_forces_directed(b, law); }, "layered box");
  }
  // the layered box has tiles of one material and tiles across interfaces
  PdBody b = build_body(test::scenario(layered_box()));
  build_bond_tiles(b);
  size_t uniform = 0;
  for (uint8_t u : b.tiles.tile_uniform) uniform += u;
  EXPECT_GT(uniform, 0u);
  EXPECT_LT(uniform, b.tiles.tile_uniform.size());
  EXPECT_TRUE(b.tiles.gather_j.empty());  // a box: every partner run is consecutive
}

TEST(BondTiles, MatchDirectedRowsWithSurfaceCorrection) {
  compare(
      layered_box("pd: {surface_correction: energy}"),
      [](PdBody& b, int) { return bond_forces(b, Compression::Capped); },
      [](PdBody& b, int) { return bond_forces_directed(b, Compression::Capped); }, "surface correction");
}

// The layered box with a compressive yield stretch of its own in each layer (Eq. 6: gelcoat -1e-3,
// CSM -2e-3, glass/epoxy -1.5e-3, so that shaking by about the critical stretch crushes many bonds
// past them; an interface bond takes the weaker side's), its layers along or across the runs.
std::string yielding_layers(bool across_runs) {
  return layered_box("pd: {compression: capped}", "", 11, 9, 10, test::with_yield_stretches(-1e-3, -2e-3, -1.5e-3),
                     across_runs);
}

// Tile entries whose bonds join another material pair than the tile's own: {lanes of different
// pairs (each lane's pair gathered from the table), one pair for all lanes}.
std::pair<size_t, size_t> mixed_entries(const PdBody& b) {
  std::pair<size_t, size_t> count{0, 0};
  const BondTiles& T = b.tiles;
  for (size_t t = 0; t < T.tile_i0.size(); ++t)
    for (uint32_t e = T.entry_offset[t]; e < T.entry_offset[t + 1]; ++e) {
      if (T.tile_uniform[t]) continue;
      const TileEntry& en = T.entry[e];
      if (!(en.flags & TileEntry::kOnePair))
        ++count.first;
      else {
        const unsigned lane = static_cast<unsigned>(__builtin_ctz(en.mask));
        const size_t i = T.tile_i0[t], j = en.gathered() ? T.gather_j[kTile * en.j + lane] : en.j + lane;
        count.second += b.material[j] != b.material[i] || b.material[i + lane] != b.material[i];
      }
    }
  return count;
}

TEST(BondTiles, MatchDirectedRowsWithEachLayersYieldStretch) {
  // capped forces of the tiles against the rows' (every lane's s_yc, interfaces included). Layers along
  // the runs give entries of one pair joining two materials, layers across them entries whose lanes
  // join different pairs; the plateau changes the forces (against the elastic law).
  for (const bool across : {false, true}) {
    const std::string yaml = yielding_layers(across);
    const std::string what = across ? "layers across the runs" : "layers along the runs";
    compare(
        yaml, [](PdBody& b, int) { return bond_forces(b, Compression::Capped); },
        [](PdBody& b, int) { return bond_forces_directed(b, Compression::Capped); }, what.c_str());
    PdBody b = build_body(test::scenario(yaml));
    build_bond_tiles(b);
    const auto [per_lane, one_pair] = mixed_entries(b);
    EXPECT_GT(across ? per_lane : one_pair, 0u) << what;
    std::mt19937 rng(1);
    shake(b, rng, 1.2 * smallest_critical_stretch(b) * b.spacing);
    PdBody e = b;
    bond_forces_directed(b, Compression::Capped);
    bond_forces_directed(e, Compression::Elastic);
    double diff = 0, fmax = 0;
    for (size_t i = 0; i < b.n; ++i) {
      diff = std::max(diff, std::abs(b.f[2][i] - e.f[2][i]));
      fmax = std::max(fmax, std::abs(e.f[2][i]));
    }
    EXPECT_GT(diff, 0.1 * fmax) << what << ": bonds crushed past s_yc";
  }
}

TEST(BondTiles, MatchDirectedRowsInPeriodicBoxesAndCurvedShapes) {
  const std::string periodic = test::box_yaml(10, 7, 6, 1e-3, "gelcoat", "  periodic: [x, y]");
  compare(
      periodic, [](PdBody& b, int) { return bond_forces(b, Compression::Elastic); },
      [](PdBody& b, int) { return bond_forces_directed(b, Compression::Elastic); }, "periodic box");
  PdBody p = build_body(test::scenario(periodic));
  build_bond_tiles(p);
  EXPECT_FALSE(p.tiles.gather_j.empty());  // partners across the wrap are gathered
  const std::string cylinder = fmt::format(R"({}
target:
  shape: {{type: cylinder, center: [0, 0, 0], radius: 4.5 mm, height: 5 mm, axis: y}}
  spacing: 1 mm
  horizon: 3.0001 mm
  material: csm
time: {{end: 1e-6}}
)",
                                           test::kLaminateMaterials);
  compare(
      cylinder, [](PdBody& b, int) { return bond_forces(b, Compression::Capped); },
      [](PdBody& b, int) { return bond_forces_directed(b, Compression::Capped); }, "cylinder");
}

TEST(BondTiles, MatchDirectedRowsUnderTheLammpsRule) {
  // step 0 is LAMMPS's set-up call (no bond fails, s0 stays +inf); then s0 follows the stretches
  const std::string yaml = layered_box("pd: {failure: lammps, compression: elastic}");
  compare(
      yaml, [](PdBody& b, int step) { return bond_forces_lammps(b, step > 0); },
      [](PdBody& b, int step) { return bond_forces_lammps_directed(b, step > 0); }, "LAMMPS rule", 0.6);
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// The tiled kernels repel crushed bonded pairs themselves and the contact list leaves those pairs
// out, taking up the bonds that break: against the directed kernel with the full list, the same
// forces, broken bonds and contact energy, step after step of random crushing (both contact rules).
TEST(BondTiles, BondedRepulsionInTheKernelMatchesTheFullContactList) {
  for (const bool lammps : {false, true}) {
    const std::string yaml = lammps ? layered_box("pd: {failure: lammps, compression: elastic, contact_rule: lammps}")
                                    : layered_box("pd: {compression: capped}");
    PdBody t = build_body(test::scenario(yaml)), r = t;
    const double dx = t.spacing;
    ShortRangeContact ct = lammps ? ShortRangeContact::lammps(dx, 0.36 * dx) : ShortRangeContact(0.9 * dx, 0.49 * dx),
                      cr = ct;
    ct.set_bonded_by_kernel(true, dx);
    const BondedContact bonded = ct.bonded();
    std::mt19937 rng(99);
    std::normal_distribution<double> N(0.0, 0.03 * dx);
    double touching = 0;
    uint64_t broken = 0;
    for (int step = 0; step < 12; ++step) {
      for (int d = 0; d < 3; ++d)
        for (auto& x : t.u[d]) x += N(rng);
      r.u = t.u;
      for (int d = 0; d < 3; ++d) {
        std::fill(t.f[d].begin(), t.f[d].end(), 0.0);
        std::fill(r.f[d].begin(), r.f[d].end(), 0.0);
      }
      if (lammps) {
        bond_forces_lammps(t, step > 0, &bonded);
        broken += bond_forces_lammps_directed(r, step > 0);
      } else {
        bond_forces(t, Compression::Capped, &bonded);
        broken += bond_forces_directed(r, Compression::Capped);
      }
      ct.compute(t);
      cr.compute(r);
      expect_same_state(t, r, lammps ? "LAMMPS rule with contact" : "capped with contact");
      const double et = ct.energy(t), er = cr.energy(r);
      EXPECT_NEAR(et, er, 1e-12 * er) << "step " << step;
      touching = std::max(touching, er);
    }
    EXPECT_GT(touching, 0.0) << "pairs come closer than the contact distance";
    EXPECT_GT(broken, 0u) << "bonds break, and their pairs join the contact list";
    EXPECT_GT(ct.rebuilds(), 1u);  // the list is rebuilt, with and without bonds broken since
  }
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// The observers on the tiles (each bond once) against the rows: damage, virial stress, von Mises
// and bond energy, on a shaken layered body with broken bonds and per-bond factors, both laws.
TEST(BondTiles, ObserversMatchTheRows) {
  for (const char* pd : {"pd: {compression: capped}", "pd: {compression: elastic, surface_correction: energy}"}) {
    const Compression law =
        std::string(pd).find("capped") != std::string::npos ? Compression::Capped : Compression::Elastic;
    PdBody b = build_body(test::scenario(layered_box(pd)));
    std::mt19937 rng(5);
    break_some_bonds(b, rng);
    shake(b, rng, 2.0 * smallest_critical_stretch(b) * b.spacing);
    bond_forces(b, law);  // builds the tiles, breaks the overstretched bonds
    shake(b, rng, 0.8 * smallest_critical_stretch(b) * b.spacing);
    std::vector<double> damage;
    expect_same_observers(b, law, pd, &damage);
    EXPECT_GT(*std::max_element(damage.begin(), damage.end()), 0.05) << pd << ": the body is damaged";
  }
  // partners across a periodic wrap (gathered): one material, and three layers with the capped law
  // and per-bond factors (tiles across an interface gather the partners' materials too)
  const std::string layered_periodic =
      layered_box("pd: {compression: capped, surface_correction: energy}", "  periodic: [x, y]");
  for (const auto& [yaml, law] :
       {std::pair{test::box_yaml(10, 7, 6, 1e-3, "gelcoat", "  periodic: [x, y]"), Compression::Elastic},
        std::pair{layered_periodic, Compression::Capped}}) {
    PdBody p = build_body(test::scenario(yaml));
    std::mt19937 rng(7);
    shake(p, rng, 0.5 * smallest_critical_stretch(p) * p.spacing);
    bond_forces(p, law);
    ASSERT_TRUE(p.tiles.built);
    bool gathered = false, mixed_gathered = false;
    for (size_t t = 0; t < p.tiles.tile_i0.size(); ++t)
      for (uint32_t e = p.tiles.entry_offset[t]; e < p.tiles.entry_offset[t + 1]; ++e) {
        gathered = gathered || p.tiles.entry[e].gathered();
        mixed_gathered = mixed_gathered || (p.tiles.entry[e].gathered() && !p.tiles.tile_uniform[t]);
      }
    ASSERT_TRUE(gathered) << "the wrap makes gathered entries";
    if (law == Compression::Capped) {
      ASSERT_TRUE(mixed_gathered) << "gathered entries across an interface";
    }
    std::vector<double> damage;
    expect_same_observers(p, law, "periodic", &damage);
    for (size_t i = 0; i < p.n; ++i) ASSERT_EQ(damage[i], 0.0) << "periodic: intact, so exactly undamaged";
  }
}

// The observers of the capped law with each layer's own s_yc (stress, energy on the plateau, damage),
// tiles against rows, layers along and across the runs.
TEST(BondTiles, ObserversMatchTheRowsWithEachLayersYieldStretch) {
  for (const bool across : {false, true}) {
    PdBody b = build_body(test::scenario(yielding_layers(across)));
    std::mt19937 rng(11);
    break_some_bonds(b, rng);
    shake(b, rng, 1.2 * smallest_critical_stretch(b) * b.spacing);
    bond_forces(b, Compression::Capped);  // builds the tiles, breaks the overstretched bonds
    std::vector<double> damage;
    expect_same_observers(b, Compression::Capped, across ? "layers across the runs" : "layers along the runs", &damage);
    EXPECT_GT(*std::max_element(damage.begin(), damage.end()), 0.05) << "the body is damaged";
  }
}

// The observers also sum the repulsion energy of the crushed pairs joined by an intact near bond
// (which the tiled force kernels apply): the same as the contact list's own sum over those pairs,
// for both contact rules, on a layered body squeezed by 15% along x (nearest pairs along x then
// touch) and shaken, open and periodic (gathered partners, tiles across interfaces).
TEST(BondTiles, ObserversSumTheCrushedBondedPairsRepulsion) {
  for (const char* extra : {"", "  periodic: [y]"}) {
    PdBody b = build_body(test::scenario(layered_box("pd: {compression: capped}", extra)));
    std::mt19937 rng(3);
    shake(b, rng, 0.03 * b.spacing);
    for (size_t i = 0; i < b.n; ++i) b.u[0][i] -= 0.15 * (b.X[0][i] - b.X[0][0]);
    bond_forces(b, Compression::Capped);  // (builds the tiles)
    ASSERT_TRUE(b.tiles.built);
    const double dx = b.spacing, skin = ShortRangeContact::lattice_skin(0.9) * dx;
    for (ShortRangeContact c : {ShortRangeContact(0.9 * dx, skin), ShortRangeContact::lammps(dx, skin)}) {
      c.set_bonded_by_kernel(true, dx);
      PdBody p = b;
      c.compute(p);  // (builds the list)
      const double want = c.energy(b) - c.energy(b, false);
      const BondedContact bonded = c.bonded();
      double got = -1;
      std::vector<double> d, s6, vm;
      observe_bonds(b, Compression::Capped, d, s6, vm, &bonded, &got);
      EXPECT_GT(want, 0.0) << "bonded pairs touch";
      EXPECT_NEAR(got, want, 1e-12 * want) << (extra[0] ? "periodic" : "open") << ", distance " << c.distance();
      observe_bonds(b, Compression::Capped, d, s6, vm, nullptr, &got);
      EXPECT_EQ(got, 0.0) << "without bonded contact";
    }
  }
}

// At rest every bond has s = 0 exactly: no bond energy, no stress, no damage (what a user reads
// off the first output row), for every material pair and each law, tiled and from the rows
// (bond_energy), before and after the tiles are built.
TEST(BondTiles, ObserversOfAnUndeformedBodyAreExactlyZero) {
  for (const char* pd : {"pd: {compression: capped}", "pd: {compression: elastic, surface_correction: energy}",
                         "pd: {compression: plastic}"}) {
    const std::string text(pd);
    const Compression law = text.find("capped") != std::string::npos    ? Compression::Capped
                            : text.find("plastic") != std::string::npos ? Compression::Plastic
                                                                        : Compression::Elastic;
    PdBody b = build_body(test::scenario(layered_box(pd)));
    EXPECT_EQ(bond_energy(b, law), 0.0) << pd << ": from the rows";
    bond_forces(b, law);
    ASSERT_TRUE(b.tiles.built) << pd;
    EXPECT_EQ(bond_energy(b, law), 0.0) << pd;
    std::vector<double> d, s6, vm;
    EXPECT_EQ(observe_bonds(b, law, d, s6, vm), 0.0) << pd;
    for (size_t i = 0; i < b.n; ++i) {
      ASSERT_EQ(vm[i], 0.0) << pd << ": von Mises of " << i;
      ASSERT_EQ(d[i], 0.0) << pd << ": damage of " << i;
    }
    for (size_t k = 0; k < s6.size(); ++k) ASSERT_EQ(s6[k], 0.0) << pd << ": stress component " << k;
  }
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// The partners come from the lattice (PdBody::partner) unless an axis wraps: each is the particle
// at the bond's reference vector.
TEST(BondTiles, PartnersFromTheLatticeSitAtTheReferenceVector) {
  const std::string cylinder = fmt::format(R"({}
target:
  shape: {{type: cylinder, center: [0, 0, 0], axis: z, radius: 5 mm, height: 4 mm}}
  spacing: 0.5 mm
  horizon: 1.5001 mm
  material: gelcoat
time: {{end: 1e-6}}
)",
                                           test::kLaminateMaterials);
  const std::string precracked = test::box_yaml(
      8, 8, 8, 1e-3, "gelcoat", "  precracks: [{normal: x, at: 4 mm, min: [0, -1 mm, -1 mm], max: [0, 9 mm, 9 mm]}]");
  size_t full_rows = 0;
  for (const std::string& yaml : {layered_box(""), cylinder, precracked}) {
    const PdBody b = build_body(test::scenario(yaml));
    ASSERT_TRUE(b.bond_j.empty()) << "the lattice gives the partners";
    for (size_t i = 0; i < b.n; ++i)
      for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
        const size_t j = b.partner(i, k);
        ASSERT_LT(j, b.n);
        const StencilEntry& e = b.stencil[b.bond_code[k] & ~kBondBroken];
        for (int d = 0; d < 3; ++d) ASSERT_NEAR(b.X[d][j] - b.X[d][i], e.xi[d], 1e-9 * b.spacing) << i << " " << k;
      }
    // find_bond: each row's entries found where they are, the missing ones (surface rows) not at all,
    // also with every third bond marked broken (the search must ignore the bit), full and partial rows
    PdBody marked = b;
    for (size_t k = 0; k < marked.bond_code.size(); k += 3) marked.bond_code[k] |= kBondBroken;
    for (const PdBody* body : {&b, static_cast<const PdBody*>(&marked)}) {
      const PdBody& p = *body;
      size_t missing = 0, full = 0;
      for (size_t i = 0; i < p.n; ++i) {
        full += p.bond_offset[i + 1] - p.bond_offset[i] == p.stencil.size();
        std::vector<char> in_row(p.stencil.size(), 0);
        for (uint32_t k = p.bond_offset[i]; k < p.bond_offset[i + 1]; ++k) {
          const uint16_t q = p.bond_code[k] & ~kBondBroken;
          in_row[q] = 1;
          ASSERT_EQ(p.find_bond(i, q), k) << i;
        }
        for (size_t q = 0; q < p.stencil.size(); ++q)
          if (!in_row[q]) {
            ++missing;
            ASSERT_EQ(p.find_bond(i, static_cast<uint16_t>(q)), p.bond_offset[i + 1]) << i << " " << q;
          }
      }
      EXPECT_GT(missing, 0u);
      full_rows += full;
    }
  }
  EXPECT_GT(full_rows, 0u) << "interior rows are full (find_bond's shortcut)";
  EXPECT_TRUE(build_body(test::scenario(layered_box("pd: {compression: plastic}"))).bond_j.empty())
      << "the plastic law too (its set lives in the tiles)";
  EXPECT_FALSE(
      build_body(test::scenario(test::box_yaml(10, 7, 6, 1e-3, "gelcoat", "  periodic: [x, y]"))).bond_j.empty())
      << "a periodic body keeps them";
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// Simple shear u_x = gamma y: the virial stress of an interior particle has its xy component, none
// of yz and xz, and the same as the rows give (pins the observers' tensor layout, c n + i).
TEST(BondTiles, SimpleShearGivesTheShearComponentOnly) {
  PdBody b = build_body(test::scenario(test::box_yaml(10, 10, 10, 1e-3, "gelcoat")));
  bond_forces(b, Compression::Elastic);
  for (size_t i = 0; i < b.n; ++i) b.u[0][i] = 1e-4 * b.X[1][i];
  std::vector<double> d1, s1, v1, d2, s2, v2;
  observe_bonds(b, Compression::Elastic, d1, s1, v1);
  observe_bonds_directed(b, Compression::Elastic, d2, s2, v2);
  size_t interior = 0;
  for (size_t i = 0; i < b.n; ++i) {
    if (b.bond_offset[i + 1] - b.bond_offset[i] != b.stencil.size()) continue;  // a full family
    ++interior;
    const double xy = s1[3 * b.n + i];
    ASSERT_GT(xy, 0.0) << i;
    EXPECT_NEAR(s1[4 * b.n + i], 0.0, 1e-9 * xy) << "yz of " << i;
    EXPECT_NEAR(s1[5 * b.n + i], 0.0, 1e-9 * xy) << "xz of " << i;
    for (size_t c = 0; c < 6; ++c) ASSERT_NEAR(s1[c * b.n + i], s2[c * b.n + i], 1e-12 * xy) << c << " of " << i;
  }
  EXPECT_GT(interior, 0u);
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// The tiled kernels and observers give the same bits for 1, 2, 3 and 5 threads (ChunkQueue's
// even-before-odd order, core/chunk_queue.hpp), on bodies long enough for 8 chunks (thin along y,
// so that the largest index offset, three planes of the numbering, is short): three
// materials with per-bond factors and the bonded repulsion, the LAMMPS rule (s0 and the smallest
// stretch written at the partners), and a body periodic along the runs (gathered partners).
TEST(BondTiles, ThreadCountsGiveTheSameBits) {
  struct Case {
    std::string name, yaml;
    bool lammps;    // the LAMMPS rule, else `law`
    bool periodic;  // gathered partners expected
    Compression law = Compression::Capped;
  };
  const std::vector<Case> cases = {
      {"layers, surface correction, bonded contact",
       layered_box("pd: {compression: capped, surface_correction: energy}", "", 32, 4, 31), false, false},
      {"LAMMPS rule, bonded contact",
       layered_box("pd: {failure: lammps, compression: elastic, contact_rule: lammps}", "", 32, 4, 31), true, false},
      {"periodic along the runs",
       test::box_yaml(32, 4, 31, 1e-3, "csm", "  periodic: [x]", "pd: {compression: capped}"), false, true},
      {"plastic law, each layer's s_yc, surface correction, bonded contact",
       layered_box("pd: {compression: plastic, surface_correction: energy}", "", 32, 4, 31,
                   test::with_yield_stretches(-1e-3, -2e-3, -1.5e-3)),
       false, false, Compression::Plastic},
  };
  const int saved = omp_get_max_threads();
  for (const Case& cs : cases) {
    PdBody b0 = build_body(test::scenario(cs.yaml));
    std::mt19937 rng(7);
    break_some_bonds(b0, rng);
    const double a = 1.2 * smallest_critical_stretch(b0) * b0.spacing;
    ShortRangeContact contact(0.9 * b0.spacing, 0.49 * b0.spacing);
    contact.set_bonded_by_kernel(true, b0.spacing);
    const BondedContact bonded = contact.bonded();
    std::vector<std::array<std::vector<double>, 3>> shakes(3);
    for (auto& s : shakes) {
      shake(b0, rng, a);
      s = b0.u;
    }
    struct Out {
      PdBody b;
      std::vector<double> damage, s6, vm;
      double energy = 0;
      uint64_t broken = 0;
    };
    auto run = [&](int threads) {
      omp_set_num_threads(threads);
      Out o{b0, {}, {}, {}};
      for (int step = 0; step < 3; ++step) {
        o.b.u = shakes[step];
        for (int d = 0; d < 3; ++d) std::fill(o.b.f[d].begin(), o.b.f[d].end(), 0.0);
        o.broken += cs.lammps ? bond_forces_lammps(o.b, step > 0, &bonded) : bond_forces(o.b, cs.law, &bonded);
      }
      o.energy = observe_bonds(o.b, cs.law, o.damage, o.s6, o.vm);
      return o;
    };
    const Out one = run(1);
    ASSERT_GE(one.b.tiles.chunk_offset.size() - 1, 8u) << cs.name << ": several chunks";
    EXPECT_GT(one.broken, 0u) << cs.name;
    if (cs.periodic) {
      EXPECT_FALSE(one.b.tiles.gather_j.empty());
    }
    if (cs.law == Compression::Plastic) {
      size_t yielded = 0;
      for (float v : plastic_set(one.b)) yielded += v != 0.0f;
      EXPECT_GT(yielded, one.b.bonds() / 10) << cs.name << ": bonds yielded";
      EXPECT_GT(*std::max_element(one.b.plastic_work.begin(), one.b.plastic_work.end()), 0.0) << cs.name;
    }
    for (int threads : {2, 3, 5}) {
      const Out o = run(threads);
      int team = 0;
#pragma omp parallel
      if (omp_get_thread_num() == 0) team = omp_get_num_threads();
      ASSERT_EQ(team, threads) << "OpenMP gave fewer threads (OMP_THREAD_LIMIT?)";
      auto same = [&](const std::vector<double>& x, const std::vector<double>& y, const char* what) {
        ASSERT_EQ(x.size(), y.size());
        EXPECT_TRUE(x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0)
            << cs.name << ", " << threads << " threads: " << what;
      };
      for (int d = 0; d < 3; ++d) same(o.b.f[d], one.b.f[d], "forces");
      same(o.b.released_energy, one.b.released_energy, "released energy");
      same(o.b.plastic_work, one.b.plastic_work, "plastic work");
      EXPECT_EQ(plastic_set(o.b), plastic_set(one.b)) << cs.name << ", " << threads << " threads: the set";
      same(o.b.s0, one.b.s0, "s0");
      same(o.damage, one.damage, "damage");
      same(o.s6, one.s6, "stress");
      same(o.vm, one.vm, "von Mises");
      EXPECT_EQ(o.b.bond_code, one.b.bond_code) << cs.name << ", " << threads << " threads";
      EXPECT_EQ(o.b.tiles.broken_log, one.b.tiles.broken_log) << cs.name;
      EXPECT_EQ(o.energy, one.energy) << cs.name;
      EXPECT_EQ(o.broken, one.broken) << cs.name;
    }
  }
  omp_set_num_threads(saved);
}

// The kernel's ChunkWork: `rows` runs on every particle once (the contact list's rows, inside the
// chunks), `then` on every particle once after every force is in (the second half kick). Their
// terms add to the kernel's as a separate pass would (to rounding), and the result has the same
// bits for any number of threads.
TEST(BondTiles, ChunkWorkRunsOnceOnEveryParticle) {
  PdBody b0 = build_body(test::scenario(layered_box("pd: {compression: capped}", "", 32, 4, 31)));
  std::mt19937 rng(3);
  break_some_bonds(b0, rng);
  shake(b0, rng, 1.2 * smallest_critical_stretch(b0) * b0.spacing);
  build_bond_tiles(b0);
  ASSERT_GE(b0.tiles.chunk_offset.size() - 1, 8u) << "several chunks";
  struct Work {
    PdBody* b;
    std::vector<int> rows, then;
    std::vector<double> seen;                                      // f_x + f_y + f_z when `then` ran
    static double term(size_t i) { return 1e-3 * double(i % 7); }  // what `rows` adds to f_x
  };
  auto run = [&](int threads, bool with_work) {
    omp_set_num_threads(threads);
    PdBody b = b0;
    Work w{&b, std::vector<int>(b.n, 0), std::vector<int>(b.n, 0), std::vector<double>(b.n, 0.0)};
    const ChunkWork rows{[](void* c, size_t i0, size_t i1) {
                           auto* k = static_cast<Work*>(c);
                           for (size_t i = i0; i < i1; ++i) {
                             ++k->rows[i];
                             k->b->f[0][i] += Work::term(i);
                           }
                         },
                         &w};
    const ChunkWork then{[](void* c, size_t i0, size_t i1) {
                           auto* k = static_cast<Work*>(c);
                           for (size_t i = i0; i < i1; ++i) {
                             ++k->then[i];
                             k->seen[i] = k->b->f[0][i] + k->b->f[1][i] + k->b->f[2][i];
                           }
                         },
                         &w};
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
    if (with_work)
      bond_forces(b, Compression::Capped, nullptr, rows, then);
    else
      bond_forces(b, Compression::Capped);
    return std::make_pair(b.f, w);
  };
  const int saved = omp_get_max_threads();
  const auto plain = run(1, false).first;
  const auto [one, w1] = run(1, true);
  double scale = 0, err = 0;
  for (size_t i = 0; i < b0.n; ++i) {
    EXPECT_EQ(w1.rows[i], 1) << "particle " << i;
    EXPECT_EQ(w1.then[i], 1) << "particle " << i;
    EXPECT_EQ(w1.seen[i], one[0][i] + one[1][i] + one[2][i]) << "`then` saw the final forces, particle " << i;
    for (int d = 0; d < 3; ++d) {
      const double expect = plain[d][i] + (d == 0 ? Work::term(i) : 0.0);
      scale = std::max(scale, std::abs(expect));
      err = std::max(err, std::abs(one[d][i] - expect));
    }
  }
  EXPECT_LT(err, 1e-12 * scale);
  for (int threads : {2, 3, 5}) {
    const auto [f, w] = run(threads, true);
    for (int d = 0; d < 3; ++d)
      EXPECT_EQ(std::memcmp(f[d].data(), one[d].data(), f[d].size() * sizeof(double)), 0) << threads << " threads";
    EXPECT_EQ(w.rows, w1.rows);
    EXPECT_EQ(w.then, w1.then);
    EXPECT_EQ(w.seen, w1.seen) << threads << " threads";
  }
  omp_set_num_threads(saved);
}

}  // namespace
}  // namespace pdlee

namespace pdlee {
namespace {

// The plastic law (Eq. 6 with a permanent set) on the layered box with each layer's own s_yc
// (yielding_layers: gelcoat -1e-3, CSM -2e-3, glass/epoxy -1.5e-3), layers along or across the
// runs, or with per-bond factors and partners across a periodic wrap.
std::vector<std::pair<std::string, std::string>> plastic_cases() {
  const std::string yielding = test::with_yield_stretches(-1e-3, -2e-3, -1.5e-3);
  return {{"layers along the runs", layered_box("pd: {compression: plastic}", "", 11, 9, 10, yielding)},
          {"layers across the runs", layered_box("pd: {compression: plastic}", "", 11, 9, 10, yielding, true)},
          {"surface correction, periodic along y", layered_box("pd: {compression: plastic, surface_correction: energy}",
                                                               "  periodic: [y]", 11, 9, 10, yielding)}};
}

// What the set did over a run: directed bonds with a set, of them those unloaded off the plateau
// (elastic stretch above s_yc by a tenth of it) at the end.
struct SetCount {
  size_t bonds = 0, yielded = 0, unloaded = 0;
};
SetCount count_sets(const PdBody& b, const std::vector<float>& sp) {
  SetCount n;
  for (size_t i = 0; i < b.n; ++i)
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
      if (b.bond_code[k] & kBondBroken) continue;
      ++n.bonds;
      if (sp[k] == 0.0f) continue;
      ++n.yielded;
      const uint32_t j = b.partner(i, k);
      const StencilEntry& e = b.stencil[b.bond_code[k]];
      const double dx = e.xi[0] + (b.u[0][j] - b.u[0][i]), dy = e.xi[1] + (b.u[1][j] - b.u[1][i]),
                   dz = e.xi[2] + (b.u[2][j] - b.u[2][i]);
      const double s = (std::sqrt(length2(dx, dy, dz)) - e.r0) * e.inv_r0;
      n.unloaded += s - sp[k] > 0.9 * b.params(b.material[i], b.material[j]).yield_stretch;
    }
  return n;
}

void expect_near_columns(const std::vector<double>& t, const std::vector<double>& r, const std::string& what) {
  double scale = 0;
  for (double v : r) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0.0) << what;
  for (size_t i = 0; i < r.size(); ++i) ASSERT_NEAR(t[i], r[i], 1e-12 * scale) << what << " of " << i;
}

// Tiles against rows under a prescribed history, the same displacements for both every step: a
// uniaxial squeeze along z to 4e-3 and back to none over 24 steps, with fresh random shaking of 0.4
// of the smallest s_c on top (bonds load and unload every step; unloaded bonds whose set exceeds s_c
// break in tension). Every step: the set of every directed bond bit for bit, the same bonds broken,
// forces, plastic work and released energy per particle to rounding (each bond once against twice:
// sums in other orders), bond energy, stress and damage of the tiled observers against the rows'.
// At the peak the tiles are dropped (the set written back to the rows) and rebuilt.
TEST(BondTiles, PlasticLawMatchesTheRowsUnderLoadingAndUnloading) {
  for (const auto& [what, yaml] : plastic_cases()) {
    PdBody t = build_body(test::scenario(yaml));
    ASSERT_TRUE(t.bond_plastic.empty()) << "no set stored before it is needed";
    PdBody r = t;
    std::mt19937 rng(21);
    const double a = 0.4 * smallest_critical_stretch(t) * t.spacing;
    uint64_t broken_t = 0, broken_r = 0;
    size_t most_yielded = 0;
    const int steps = 24;
    for (int step = 1; step <= steps; ++step) {
      const double eps = 4e-3 * (1.0 - std::abs(2.0 * step / steps - 1.0));
      shake(t, rng, a);
      for (size_t i = 0; i < t.n; ++i) t.u[2][i] -= eps * (t.X[2][i] - t.X[2][0]);
      r.u = t.u;
      for (int d = 0; d < 3; ++d) {
        std::fill(t.f[d].begin(), t.f[d].end(), 0.0);
        std::fill(r.f[d].begin(), r.f[d].end(), 0.0);
      }
      broken_t += bond_forces(t, Compression::Plastic);
      broken_r += bond_forces_directed(r, Compression::Plastic);
      const std::string at = what + ", step " + std::to_string(step);
      ASSERT_TRUE(t.tiles.holds_plastic()) << at;
      ASSERT_FALSE(r.tiles.built) << at << ": the rows' body stays on the rows";
      expect_same_state(t, r, at.c_str());
      ASSERT_EQ(broken_t, broken_r) << at;
      const std::vector<float> set = plastic_set(t);
      ASSERT_EQ(set.size(), r.bond_plastic.size()) << at;
      ASSERT_EQ(std::memcmp(set.data(), r.bond_plastic.data(), set.size() * sizeof(float)), 0)
          << at << ": the set of every bond, bit for bit";
      most_yielded = std::max(most_yielded, count_sets(r, r.bond_plastic).yielded);
      expect_near_columns(t.plastic_work, r.plastic_work, at + ": plastic work");
      expect_same_observers(t, Compression::Plastic, at);
      const double et = bond_energy(t, Compression::Plastic), er = bond_energy(r, Compression::Plastic);
      ASSERT_NEAR(et, er, 1e-12 * er) << at << ": bond energy, tiles against rows";
      if (step == steps / 2) {
        t.invalidate_tiles();
        ASSERT_FALSE(t.tiles.built);
        ASSERT_EQ(t.bond_plastic, r.bond_plastic) << at << ": the set written back";
      }
    }
    // the history did what it is for: a real fraction of the bonds yielded, of those many unloaded
    // off the plateau, and bonds broke (in tension, on their elastic stretch)
    const SetCount n = count_sets(r, r.bond_plastic);
    EXPECT_GT(most_yielded, n.bonds / 5) << what << ": bonds yielded";
    EXPECT_GT(n.unloaded, n.yielded / 2) << what << ": yielded bonds unloaded";
    EXPECT_GT(broken_r, 0u) << what;
    double work = 0;
    for (double w : r.plastic_work) work += w;
    EXPECT_GT(work, 0.0) << what;
  }
}

// The same two kernels each driving its own body (symplectic Euler): a uniform squeeze along z
// (velocity -g (z - z_mid), enough to pass every layer's s_yc) that rebounds off the set. Positions,
// sets and energies stay together to rounding over the run (a bond's yield or break decision could
// part them only if its stretch fell within rounding of s_yc or s_c).
TEST(BondTiles, PlasticLawIntegratedOnTilesAndRowsGivesThePositionsOfTheRows) {
  const auto [what, yaml] = plastic_cases()[0];
  PdBody t = build_body(test::scenario(yaml));
  double zlo = 1e300, zhi = -1e300;
  for (size_t i = 0; i < t.n; ++i) {
    zlo = std::min(zlo, t.X[2][i]);
    zhi = std::max(zhi, t.X[2][i]);
  }
  const double g = 1500.0, zmid = 0.5 * (zlo + zhi);  // 1/s: +-6.8 m/s at the faces
  for (size_t i = 0; i < t.n; ++i) t.v[2][i] = -g * (t.X[2][i] - zmid);
  PdBody r = t;
  const double dt = 0.5 * stable_time_step(t);
  size_t most_yielded = 0;
  auto step = [&](PdBody& b, bool tiles) {
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
    if (tiles)
      bond_forces(b, Compression::Plastic);
    else
      bond_forces_directed(b, Compression::Plastic);
    for (int d = 0; d < 3; ++d)
      for (size_t i = 0; i < b.n; ++i) {
        b.v[d][i] += dt * b.f[d][i] / b.mass[i];
        b.u[d][i] += dt * b.v[d][i];
      }
  };
  double umax = 0, err = 0;
  for (int k = 0; k < 300; ++k) {
    step(t, true);
    step(r, false);
    most_yielded = std::max(most_yielded, count_sets(r, r.bond_plastic).yielded);
    for (int d = 0; d < 3; ++d)
      for (size_t i = 0; i < t.n; ++i) {
        umax = std::max(umax, std::abs(r.u[d][i]));
        err = std::max(err, std::abs(t.u[d][i] - r.u[d][i]));
      }
  }
  EXPECT_LE(err, 1e-12 * umax) << "positions, tiles against rows";
  EXPECT_EQ(t.bond_code, r.bond_code);
  const std::vector<float> set = plastic_set(t);
  size_t differ = 0, bits = 0;
  for (size_t k = 0; k < set.size(); ++k) {
    differ += std::abs(set[k] - r.bond_plastic[k]) > 1e-9f;
    bits += set[k] != r.bond_plastic[k];
  }
  EXPECT_EQ(differ, 0u) << "sets";
  double wt = 0, wr = 0;
  for (size_t i = 0; i < t.n; ++i) {
    wt += t.plastic_work[i];
    wr += r.plastic_work[i];
  }
  EXPECT_GT(wr, 0.0);
  EXPECT_NEAR(wt, wr, 1e-9 * wr) << "plastic work";
  std::vector<double> d1, s1, v1, d2, s2, v2;
  EXPECT_NEAR(observe_bonds(t, Compression::Plastic, d1, s1, v1),
              observe_bonds_directed(r, Compression::Plastic, d2, s2, v2),
              1e-9 * observe_bonds_directed(r, Compression::Plastic, d2, s2, v2))
      << "bond energy";
  const SetCount n = count_sets(r, r.bond_plastic);
  EXPECT_GT(most_yielded, n.bonds / 5) << "bonds yielded";
  EXPECT_GT(n.unloaded, n.yielded / 2) << "yielded bonds unloaded (the rebound)";
  std::printf(
      "integrated: max |u| %.3g m, max difference %.3g m; bonds %zu, yielded at most %zu, with a set %zu, "
      "unloaded %zu at the end; sets not the same bits: %zu\n",
      umax, err, n.bonds, most_yielded, n.yielded, n.unloaded, bits);
}

}  // namespace
}  // namespace pdlee
