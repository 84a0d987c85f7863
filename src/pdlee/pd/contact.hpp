#pragma once
// Short-range repulsion between any two PD particles closer than the contact distance, bonded or
// not (so crushed material under Eq. 6's cap cannot pass through itself, and fragments collide).
// Candidate pairs come from a cell list with a skin; the list is rebuilt only when two particles
// may have come closer by more than the skin since the last build. With bonded_by_kernel, the pairs joined
// by an intact bond are the tiled bond kernel's (pd/kernels.hpp, BondedContact): the list leaves
// them out, and takes up the bonds the kernel breaks (b.tiles.broken_log) until the next build.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pdlee/pd/body.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

class ShortRangeContact {
 public:
  ShortRangeContact() = default;
  ShortRangeContact(double contact_distance, double skin) : distance_(contact_distance), skin_(skin) {}
  // LAMMPS's peri styles: the contact distance of a pair is min(0.9 |X_i - X_j|, 1.35 l), from the
  // reference positions, l = the lattice constant.
  static constexpr double kLammpsDistance = 1.35;  // in lattice constants
  static ShortRangeContact lammps(double lattice_constant, double skin) {
    ShortRangeContact c(kLammpsDistance * lattice_constant, skin);
    c.lammps_ = true;
    return c;
  }

  // The skin for a simple cubic lattice, in spacings: as large as it can be while the list of a body
  // at rest holds the same lattice neighbours as with a skin of 0.3 (the next shell of neighbours
  // stays outside), so a larger skin costs nothing per step and rebuilds come less often.
  static double lattice_skin(double distance_in_spacings);

  // The tiled bond kernel applies the repulsion of intact bonded pairs up to bonded_reach()
  // (BondedContact); reach in lattice spacings' units of length.
  void set_bonded_by_kernel(bool on, double spacing) {
    bonded_by_kernel_ = on;
    bonded_reach_ = 1.75 * spacing;  // the nearest 26 neighbours (|n| <= sqrt 3)
    offset_.clear();                 // rebuild (with the near-bond tables of this reach)
  }
  [[nodiscard]] bool bonded_by_kernel() const { return bonded_by_kernel_; }
  [[nodiscard]] double bonded_reach() const { return bonded_reach_; }
  // What the bond kernel needs to repel the bonded pairs (the same distances as this list's).
  [[nodiscard]] BondedContact bonded() const { return {distance_, lammps_, bonded_reach_}; }

  // Adds the repulsion to b.f; rebuilds the list when needed. moved: a bound on how far any particle
  // has moved since the previous call (the integrator knows it for free), or negative if unknown.
  // compute = prepare, add_rows over all particles, take_broken, add_broken_pairs. The integrator
  // runs them apart: prepare before its bond kernel, which runs the rows and the broken pairs inside
  // its chunks (ChunkWork, pd/kernels.hpp: add_chunk_rows), and take_broken after it.
  void compute(PdBody& b, double moved = -1);
  // Rebuilds the list when needed (it reads positions only, so it may come before this step's bond
  // kernel; with bonded_by_kernel it builds the body's tiles if they are not yet).
  void prepare(PdBody& b, double moved = -1);
  // The repulsion of the listed pairs on the particles [lo, hi) (each row adds to f[i] only).
  void add_rows(PdBody& b, size_t lo, size_t hi) const;
  // After a bond kernel: takes up the bonds it broke (b.tiles.broken_log) until the next build.
  void take_broken(PdBody& b);
  // The repulsion of every pair whose bond broke since the build, at both ends.
  void add_broken_pairs(PdBody& b) const { add_broken_pairs(b, 0, b.n); }
  // Inside a tiled bond kernel's chunk [lo, hi): its rows, then the broken pairs (i, j) with i in
  // [lo, hi), at both ends (j - i is at most the largest bond offset, so j lies where the chunk's
  // tiles write too).
  void add_chunk_rows(PdBody& b, size_t lo, size_t hi) const {
    add_rows(b, lo, hi);
    add_broken_pairs(b, lo, hi);
  }
  // The repulsion energy: the listed pairs, the broken pairs and (bonded_pairs) the intact bonded
  // pairs the bond kernel repels (observe_bonds sums those faster, on its tiles).
  [[nodiscard]] double energy(const PdBody& b, bool bonded_pairs = true) const;
  [[nodiscard]] size_t rebuilds() const { return rebuilds_; }
  // passes over all particles' displacements, and steps whose movers were checked (see prepare)
  [[nodiscard]] size_t displacement_scans() const { return scans_; }
  [[nodiscard]] size_t mover_checks() const { return mover_checks_; }
  [[nodiscard]] size_t candidate_pairs() const { return nbr_.size(); }
  [[nodiscard]] double distance() const { return distance_; }
  void build(const PdBody& b);
  // Everything a later call reads (the lists, their build's cells and displacements, the movers),
  // for checkpoints: a resumed run rebuilds when the uninterrupted one would.
  void state(class StateArchive& a);

 private:
  // A bound on the largest |d_i - d_j| of the displacements d since the last build; also finds the
  // movers (|d_i| > skin / 4, ascending), which are valid if no more than mover_limit().
  double scan_displacements(const PdBody& b);
  [[nodiscard]] static size_t mover_limit(size_t n) { return std::clamp<size_t>(n / 16, 16, 512); }
  // The smallest gap r - distance between a mover and a particle it does not list (not in its row,
  // not an intact near-bond partner (bonded_by_kernel), not a broken pair), at most skin / 2;
  // negative: they touch, and the list must be rebuilt.
  [[nodiscard]] double mover_gap(const PdBody& b) const;
  [[nodiscard]] bool listed(const PdBody& b, uint32_t i, uint32_t j) const;
  // The candidate ranges of the cell-ordered arrays for a particle in cell c (the cells around it);
  // returns their number x 2 (begin, end pairs).
  size_t cell_ranges(const PdBody& b, const std::array<int, 3>& c, size_t* ranges) const;
  [[nodiscard]] static double wrapped(const PdBody& b, int d, double p) {
    if (!b.periodic[d]) return p;
    const double L = b.dims[d] * b.spacing, o = b.origin[d] - 0.5 * b.spacing;
    return o + std::fmod(std::fmod(p - o, L) + L, L);
  }
  // (clamped in double: a far outlier's cell index could overflow an int)
  [[nodiscard]] int cell_of(double w, int d) const {
    return static_cast<int>(std::clamp(std::floor((w - grid_lo_[d]) / grid_width_[d]), 0.0, double(grid_n_[d] - 1)));
  }
  template <bool Periodic, bool Lammps>
  void add_rows(PdBody& b, size_t lo, size_t hi) const;
  void add_broken_pairs(PdBody& b, size_t lo, size_t hi) const;  // (pairs (i, j) with i in [lo, hi))
  // f(k) for each intact bond k of i within the bonded reach (after the first build)
  template <class F>
  void for_each_near_bond(const PdBody& b, size_t i, F&& f) const {
    if (near_.empty()) return;
    const uint32_t k0 = b.bond_offset[i], k1 = b.bond_offset[i + 1];
    const uint16_t* code = b.bond_code.data();
    if (k1 - k0 == b.stencil.size()) {
      for (uint16_t q : near_)  // a full row: bond q at position q
        if (!(code[k0 + q] & kBondBroken)) f(k0 + q);
      return;
    }
    // a row lists its bonds in stencil order: the near ones lie between the first and last near entry
    const uint16_t hi = near_.back();
    for (uint32_t k = b.first_bond_from(i, near_.front()); k < k1 && (code[k] & ~kBondBroken) <= hi; ++k)
      if (!(code[k] & kBondBroken) && near_flag_[code[k]]) f(k);
  }
  double distance_ = 0, skin_ = 0;  // distance_: the largest contact distance of any pair
  bool lammps_ = false, bonded_by_kernel_ = false;
  double bonded_reach_ = 0;
  std::vector<uint16_t> near_;      // stencil entries within the bonded reach, ascending
  std::vector<uint8_t> near_flag_;  // per stencil entry: 1 if within it (both set by each build)
  uint64_t tiles_generation_ = 0;   // b.tiles.generation at the last build
  // the pairs whose bond broke since the last build (bonded_by_kernel), i < j, sorted
  std::vector<std::pair<uint32_t, uint32_t>> broken_since_build_;
  // Linear repulsion k (d - r) along the line of centres, k = factor * c V_i V_j / delta.
  static double stiffness(const PdBody& b, size_t i, size_t j) {
    return b.params(b.material[i], b.material[j]).contact_k * b.volume[i] * b.volume[j];
  }
  // The present separation x_j - x_i (minimum image) into dx, dy, dz; returns its square.
  static double separation(const PdBody& b, uint32_t i, uint32_t j, double& dx, double& dy, double& dz) {
    dx = (b.X[0][j] + b.u[0][j]) - (b.X[0][i] + b.u[0][i]);
    dy = (b.X[1][j] + b.u[1][j]) - (b.X[1][i] + b.u[1][i]);
    dz = (b.X[2][j] + b.u[2][j]) - (b.X[2][i] + b.u[2][i]);
    minimum_image(b, dx, dy, dz);
    return dx * dx + dy * dy + dz * dz;
  }
  [[nodiscard]] double pair_force(const PdBody& b, uint32_t i, uint32_t j, double d0, double& dx, double& dy,
                                  double& dz) const;
  double pair_distance(const PdBody& b, size_t i, size_t j) const;
  std::vector<uint32_t> offset_, nbr_;
  std::vector<double> dist_;  // contact distance of each candidate pair (LAMMPS rule only)
  struct Scratch {
    std::array<std::vector<double>, 3> x, xs;
    std::vector<uint32_t> head, order, fill;
    std::vector<std::array<int, 3>> cell;
    std::vector<size_t> cell_id;
    std::vector<std::vector<uint32_t>> rows, stamps, candidates, movers;
  } scratch_;
  std::array<std::vector<double>, 3> u_at_build_;
  double drift_ = 0;  // a bound on the largest |d_i - d_j| since the build
  // The cell grid of the last build (its cells at least distance + skin wide).
  std::array<double, 3> grid_lo_{}, grid_width_{1, 1, 1};
  std::array<int, 3> grid_n_{1, 1, 1};
  // The movers of the last scan, and the sum of the steps' largest displacements since it.
  std::vector<uint32_t> movers_;
  bool movers_valid_ = false;
  double mover_drift_ = 0;
  // mover_gap at the last check (negative: none since the scan), and the steps' displacements since
  double gap_ = -1, gap_drift_ = 0;
  size_t scans_ = 0, mover_checks_ = 0;
  size_t rebuilds_ = 0;
};

}  // namespace pdlee
