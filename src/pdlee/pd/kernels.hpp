#pragma once
// Loops over bonds and pairs; each adds into the force arrays of the body.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pdlee/pd/body.hpp"

namespace pdlee {

// Eq. 1-6: bond forces of every intact bond; bonds whose stretch exceeds the critical stretch break
// (irreversibly) before contributing. Returns the number of directed bonds broken in this call.
// Short-range repulsion of the pairs joined by an intact bond no longer than `reach` (the lattice's
// nearest 26 neighbours), applied by the tiled kernels (which have the bond's length at hand)
// instead of the contact list: k (d0 - r) for r < d0, k = contact_k V_i V_j, d0 = distance, or
// min(0.9 |xi|, distance) under the LAMMPS rule. The contact list (pd/contact.hpp) then leaves such
// pairs out.
// A pair's contact distance: `distance`, or under the LAMMPS rule min(0.9 r0, distance), r0 its
// reference length (LAMMPS's peri styles).
inline double pair_contact_distance(double r0, double distance, bool lammps) {
  return lammps ? std::min(0.9 * r0, distance) : distance;
}
struct BondedContact {
  double distance = 0;
  bool lammps = false;
  double reach = 0;
  // d0 of a bonded pair of reference length r0; 0 beyond the reach (never touching in the kernel:
  // the contact list has such pairs)
  [[nodiscard]] double of(double r0) const { return r0 <= reach ? pair_contact_distance(r0, distance, lammps) : 0.0; }
};

// Work on particles [i0, i1) that a bond kernel runs inside its parallel region, for every particle
// once, so that it needs no region of its own. `rows` adds to the forces of [i0, i1) only (the
// contact list's rows): the tiled kernels run it at the start of each chunk, on the chunk's
// particles (a chunk writes only to itself and the next one, so the order of every particle's terms
// stays fixed for any number of threads), where it reads the positions the chunk then uses.
// `then` runs once every force is in (the second half kick), on each thread's share
// (PdBody::thread_share).
struct ChunkWork {
  void (*run)(void* ctx, size_t i0, size_t i1) = nullptr;
  void* ctx = nullptr;
};

// stress6 (optional, 6 n, zeroed by the caller): the bonds' virial sum_j (x_j - x_i) (x) f_ij per
// particle, component c of i at stress6[c n + i] (observe_bonds' sums before the 1/(2 V_i)), summed
// on the way by the tiled kernels (every law runs on them), over the bonds intact after the call.
uint64_t bond_forces(PdBody& b, Compression law, const BondedContact* contact = nullptr, ChunkWork rows = {},
                     ChunkWork then = {}, double* stress6 = nullptr);

// LAMMPS peri/pmb (pd.failure: lammps, elastic bonds): every intact bond acts first, then breaks if
// s > min(s0_i, s0_j) of the previous step; afterwards s0_i = s00 - alpha * (smallest stretch of the
// bonds intact at the start of the step), +inf without bonds. update_s0 = false on the set-up call,
// where LAMMPS has no bonds yet (so no bond can fail on the first step).
uint64_t bond_forces_lammps(PdBody& b, bool update_s0, const BondedContact* contact = nullptr, ChunkWork rows = {},
                            ChunkWork then = {}, double* stress6 = nullptr);

// The same two laws computed per directed bond, row by row (each bond twice, once from each end):
// the reference the tiled kernels (pd/bond_tiles.cpp) are tested against. The plastic law keeps
// its set in PdBody::bond_plastic here (tiles that hold it are written back and dropped first).
uint64_t bond_forces_directed(PdBody& b, Compression law);
uint64_t bond_forces_lammps_directed(PdBody& b, bool update_s0);

// The stencil as columns (xi_x, xi_y, xi_z, |xi|, 1/|xi|, volume factor; ns each) plus `extra`
// zeroed columns: the kernels read plain doubles per stencil index.
std::vector<double> stencil_columns(const PdBody& b, size_t extra = 0);
void stencil_columns(const PdBody& b, size_t extra, std::vector<double>& into);

// Derives b.tiles from the bond rows (done by the kernels on first use).
void build_bond_tiles(PdBody& b);

// The plastic set s_p of every directed bond (PdBody::bond_offset's order; 0 for a broken bond):
// from the tiles where they hold it, else the rows; empty where neither has one (every set is 0).
std::vector<float> plastic_set(const PdBody& b);

struct Energies {
  double kinetic = 0, bond = 0, contact = 0, released = 0, plastic = 0, indenter = 0;
  double dissipated = 0;  // damping and friction of DEM contacts
  double absorbed = 0;    // taken out by absorbing boundaries
  [[nodiscard]] double total() const {
    return kinetic + bond + contact + released + plastic + indenter + dissipated + absorbed;
  }
};
double kinetic_energy(const PdBody& b);
double bond_energy(const PdBody& b, Compression law);

// The von Mises stress of a symmetric tensor (xx yy zz xy yz xz).
inline double von_mises(const double* q) {
  return std::sqrt(0.5 *
                       ((q[0] - q[1]) * (q[0] - q[1]) + (q[1] - q[2]) * (q[1] - q[2]) + (q[2] - q[0]) * (q[2] - q[0])) +
                   3.0 * (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]));
}

// Eq. 7 (with V_j weights): 0 intact, 1 isolated.
void compute_damage(const PdBody& b, std::vector<double>& damage);

// One pass over the bonds for the observers: damage (Eq. 7), virial stress
// sigma_i = 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij (6 components: xx yy zz xy yz xz, component c of
// particle i at stress6[c n + i]) and von Mises; returns the bond energy.
// Each bond once, on the tiles built by the force kernels (a body whose forces were never computed,
// or the plastic law's before its first tiled force call: the rows). With contact and contact_energy: also the
// repulsion energy of the crushed pairs joined by an intact bond within contact->reach (which the tiled force kernels
// apply), into *contact_energy; NaN where the rows were used (then ShortRangeContact::energy has it).
double observe_bonds(const PdBody& b, Compression law, std::vector<double>& damage, std::vector<double>& stress6,
                     std::vector<double>& von_mises, const BondedContact* contact = nullptr,
                     double* contact_energy = nullptr);
// The same row by row, each bond from both ends: the reference.
double observe_bonds_directed(const PdBody& b, Compression law, std::vector<double>& damage,
                              std::vector<double>& stress6, std::vector<double>& von_mises);

// Silling-Askari stable step: min_i sqrt(2 m_i / sum_j c_ij V_i V_j nu_ij / |xi_ij|).
double stable_time_step(const PdBody& b);

// Minimum-image correction for periodic boxes.
inline void minimum_image(const PdBody& b, double& dx, double& dy, double& dz) {
  if (b.periodic[0]) {
    double L = b.dims[0] * b.spacing;
    dx -= L * std::nearbyint(dx / L);
  }
  if (b.periodic[1]) {
    double L = b.dims[1] * b.spacing;
    dy -= L * std::nearbyint(dy / L);
  }
  if (b.periodic[2]) {
    double L = b.dims[2] * b.spacing;
    dz -= L * std::nearbyint(dz / L);
  }
}

}  // namespace pdlee
