#pragma once
// The PD body: structure of arrays for particles, compressed (CSR) directed bond lists with a
// lattice-stencil index per bond, and a material-pair table. Flat arrays only (GPU-ready).
#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pdlee/core/chunk_queue.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// Parameters of the bond law for one material pair (symmetric).
struct BondParams {
  double c = 0;  // micromodulus (N/m^6), after calibration
  double critical_stretch = std::numeric_limits<double>::infinity();
  double yield_stretch = -std::numeric_limits<double>::infinity();  // s_yc (Eq. 6), <= 0
  double contact_k = 0;  // short-range repulsion stiffness per V_i V_j (N/m per m^6)
};

// What was derived for one material or interface, reported in summary.json and resolved.yaml.
struct DerivedPair {
  std::string name;
  int a = 0, b = 0;
  double micromodulus = 0, critical_stretch = 0, yield_stretch = 0;
  double effective_youngs_modulus = 0;   // discrete bulk lattice, uniaxial-strain calibration, nu = 1/4
  double effective_fracture_energy = 0;  // energy to cut every bond crossing a lattice plane
  double input_fracture_energy = 0;      // 0 when not given
};

constexpr uint16_t kBondBroken = 0x8000;
constexpr size_t kTile = 8;  // particles per tile of the tiled bond kernel

// One entry of the tiled bond kernel: the bonds of stencil offset q from the (up to) kTile
// consecutive particles of a tile to their partners, each bond owned by its lower-index end.
struct TileEntry {
  uint32_t j;     // partner of lane 0, lane t's being j + t; or, gathered, a slot of gather_j
  uint16_t q;     // stencil index
  uint8_t mask;   // lanes whose bond is intact (cleared when it breaks)
  uint8_t flags;  // kGathered, kOnePair
  // partners not consecutive (periodic wrap): lane t's is gather_j[8 j + t]
  static constexpr uint8_t kGathered = 1;
  // every lane's bond joins the same two materials (the law's constants are broadcast, not gathered)
  static constexpr uint8_t kOnePair = 2;
  // the plastic law: some lane's set is not 0 (else the kernel need not load the slots)
  static constexpr uint8_t kHasSet = 4;
  [[nodiscard]] bool gathered() const { return flags & kGathered; }
};
// Tiles: runs of consecutive particles along the fastest lattice axis, cut into pieces of kTile;
// chunks: consecutive tiles, any chunk_span of them spanning more than the largest owned index
// offset, so a chunk writes only to itself and the next chunk_span; chunks closer than that run one
// after the other in a fixed order (core/chunk_queue.hpp: deterministic for any number of threads).
struct BondTiles {
  bool built = false;
  uint64_t generation = 0;             // counts the builds (the contact list rebuilds on a new one)
  std::vector<uint32_t> tile_i0;       // first particle of each tile
  std::vector<uint8_t> tile_lanes;     // particles in it (1..kTile)
  std::vector<uint8_t> tile_uniform;   // 1: the tile and all its partners are of one material
  std::vector<uint32_t> entry_offset;  // tiles + 1
  std::vector<TileEntry> entry;
  std::vector<uint32_t> gather_j;  // kTile per gathered entry
  std::vector<float> scale;        // kTile per entry, with per-bond factors only
  // The plastic law's set s_p (PlasticBond), kTile per entry, updated by the force kernel; while
  // filled it, not PdBody::bond_plastic, holds the set of every intact bond (plastic_set()).
  std::vector<float> plastic;
  [[nodiscard]] bool holds_plastic() const { return built && !plastic.empty(); }
  std::vector<uint32_t> chunk_offset;  // chunks + 1, in tiles
  size_t chunk_span = 1;               // a chunk writes to itself and the next chunk_span (ChunkQueue's span)
  std::vector<uint16_t> reverse;       // stencil index of -n for each stencil entry
  // The bonds the last kernel call broke, (i, j) with i < j, sorted (the contact list takes them up).
  std::vector<std::pair<uint32_t, uint32_t>> broken_log;
  // What a kernel call sets up, kept for the next (fresh allocations every step cost a few
  // microseconds on a small body); contents rebuilt by every call, not copied with the body.
  struct Scratch {
    std::vector<double> tab, soa;
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> logs;
    std::unique_ptr<ChunkQueue> queue;
    Scratch() = default;
    Scratch(const Scratch&) {}
    Scratch& operator=(const Scratch&) { return *this; }
    Scratch(Scratch&&) = default;
    Scratch& operator=(Scratch&&) = default;
    ~Scratch() = default;
  } scratch;
};

struct PdBody {
  // lattice
  double spacing = 0, horizon = 0;
  Vec3 origin;
  std::array<int, 3> dims{0, 0, 0};
  std::array<bool, 3> periodic{false, false, false};
  std::vector<StencilEntry> stencil;

  // particles (SoA)
  size_t n = 0;
  std::array<std::vector<double>, 3> X, u, v, f;  // reference position, displacement, velocity, force
  std::vector<double> mass, volume;
  std::vector<double> family_volume;  // sum_j V_j of the initial family (Eq. 7 denominator)
  std::vector<uint8_t> material, layer;
  std::vector<int32_t> material32;      // the same as 32-bit ints: vector gathers need them
  std::vector<uint8_t> mixed_family;    // 1 if some bond partner is of another material
  std::vector<double> depth;            // inward distance from the impact surface (layers, surface regions)
  std::vector<double> released_energy;  // energy of the bonds broken at i (half per directed bond)
  std::vector<double> plastic_work;     // dissipated by the plastic compression law at i

  // directed bonds (CSR): each bond i->j stored in i's row; both copies see the same stretch
  std::vector<uint32_t> bond_offset;  // n + 1
  // Partner of each directed bond; read it through partner(). Kept only where the lattice cannot
  // give it (periodic bodies, the plastic law's row kernel, a lattice box much larger than the
  // body): otherwise it is cell_particle[cell_of[i] + stencil_step[q]], and the 4 bytes per
  // directed bond (a third of the body's memory) are not stored.
  std::vector<uint32_t> bond_j;
  std::vector<uint32_t> cell_of;        // linear lattice cell of each particle (without bond_j)
  std::vector<uint32_t> cell_particle;  // the particle in each cell of the lattice box, or UINT32_MAX
  std::vector<int64_t> stencil_step;    // linear cell offset of each stencil entry
  [[nodiscard]] uint32_t partner(size_t i, size_t k) const {
    if (!bond_j.empty()) return bond_j[k];
    return cell_particle[static_cast<size_t>(static_cast<int64_t>(cell_of[i]) +
                                             stencil_step[bond_code[k] & ~kBondBroken])];
  }
  std::vector<uint16_t>
      bond_code;  // stencil index | kBondBroken; a row's codes ascend, each once (pd/contact.hpp relies on it)
  // The first directed bond of i's row whose stencil entry is q or later (q: an index into stencil,
  // without kBondBroken; broken bonds count): a full row holds entry q at position q, any other is
  // searched (its codes ascend).
  [[nodiscard]] uint32_t first_bond_from(size_t i, uint16_t q) const {
    assert(q < stencil.size());
    const uint32_t k0 = bond_offset[i], k1 = bond_offset[i + 1];
    if (k1 - k0 == stencil.size()) return k0 + q;
    const uint16_t* c = bond_code.data();
    return static_cast<uint32_t>(
        std::partition_point(c + k0, c + k1, [q](uint16_t code) { return (code & ~kBondBroken) < q; }) - c);
  }
  // The particles [first, second) that thread t of a team of nthreads takes in the per-particle
  // loops (integrator, contact pass): those of the bond-kernel chunks the thread starts with
  // (ChunkQueue), so that a core streams the data its own chunks have just used; an even split
  // without tiles, or with fewer chunks than threads.
  [[nodiscard]] std::pair<size_t, size_t> thread_share(size_t t, size_t nthreads) const {
    const size_t nchunk = tiles.built ? tiles.chunk_offset.size() - 1 : 0;
    if (nchunk < nthreads) return {n * t / nthreads, n * (t + 1) / nthreads};
    return {chunk_begin(t * nchunk / nthreads), chunk_begin((t + 1) * nchunk / nthreads)};
  }
  // The first particle of bond-kernel chunk c (n for c = the number of chunks).
  [[nodiscard]] size_t chunk_begin(size_t c) const {
    return c + 1 >= tiles.chunk_offset.size() ? n : tiles.tile_i0[tiles.chunk_offset[c]];
  }
  // The directed bond of stencil entry q in i's row, broken or not, or bond_offset[i + 1] if i has none.
  [[nodiscard]] uint32_t find_bond(size_t i, uint16_t q) const {
    const uint32_t k = first_bond_from(i, q), k1 = bond_offset[i + 1];
    return k < k1 && (bond_code[k] & ~kBondBroken) == q ? k : k1;
  }
  std::vector<float> bond_scale;  // partial volume x surface correction
  bool per_bond_scale = false;    // false: bond_scale equals the stencil's volume factor
  // Plastic stretch s_p of each directed bond (Compression::Plastic; empty: 0 everywhere, allocated
  // only when needed), both copies equal, 0 once broken. While the tiles hold the set
  // (BondTiles::holds_plastic) these rows are stale: read it through plastic_set() (kernels.hpp).
  std::vector<float> bond_plastic;
  // The tiled bond kernel's copy of the intact bonds, each undirected bond once (pd/bond_tiles.cpp);
  // derived from the rows above on first use. Code that changes bond_code outside the kernels must
  // call invalidate_tiles(), which writes the tiles' plastic set back into bond_plastic.
  BondTiles tiles;
  void invalidate_tiles();

  // LAMMPS peri/pmb failure rule (pd.failure: lammps): per-particle critical stretch s0, and the
  // alpha of each material; s0 starts at +inf (no bond can fail on the first step)
  std::vector<double> s0, s0_next, alpha;  // s0_next: +inf between force calls (the kernels' scratch)

  // material pairs
  int nmat = 0;
  std::vector<BondParams> pair;  // nmat x nmat
  std::vector<DerivedPair> derived;
  std::vector<std::string> material_names, layer_names;
  LatticeSums sums{};

  [[nodiscard]] size_t bonds() const { return bond_code.size(); }
  // The factor of directed bond k (partial volume x surface correction): stored per bond only when
  // a surface correction makes them differ, else the stencil's (4 bytes per bond saved).
  [[nodiscard]] double bond_factor(size_t k) const {
    return per_bond_scale ? static_cast<double>(bond_scale[k]) : stencil[bond_code[k] & ~kBondBroken].volume_factor;
  }
  [[nodiscard]] const BondParams& params(int a, int b) const { return pair[a * nmat + b]; }
  [[nodiscard]] Vec3 position(size_t i) const { return {X[0][i] + u[0][i], X[1][i] + u[1][i], X[2][i] + u[2][i]}; }
  [[nodiscard]] Vec3 box_length() const { return {dims[0] * spacing, dims[1] * spacing, dims[2] * spacing}; }
};

// Builds the body from a validated scenario: lattice fill, materials, bonds, corrections.
PdBody build_body(const Scenario& sc);

// Material-pair table from the scenario's materials, interfaces and PD options.
void build_pair_table(const Scenario& sc, PdBody& b);

}  // namespace pdlee
