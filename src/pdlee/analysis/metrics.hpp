#pragma once
// Observers: per-particle fields and scalar metrics read from the state, never changing it.
#include <cstdint>
#include <string>
#include <vector>

#include "pdlee/solver/simulation.hpp"

namespace pdlee {

struct Fields {
  // stress6: component c of particle i at c n + i
  std::vector<double> damage, stress6, von_mises;
  double bond_energy = 0;            // summed by observe_bonds on the way
  double bonded_contact_energy = 0;  // the crushed bonded pairs' repulsion (observe_bonds; NaN: not summed)
};

// The interfaces and layers that the per-interface and per-layer metrics are taken over; fixed at
// the build, so the time series has the same columns from the first row to the last.
struct BodyGroups {
  // Interfaces: the pairs a < b of different materials that some bond of the built body joins,
  // named "<a>_<b>" after the materials (a layer thinner than the horizon lets its two neighbours bond).
  std::vector<std::string> interface_names;
  std::vector<int> interface_of;    // nmat x nmat: the interface joining two materials, or -1
  double cross_bonds_per_area = 0;  // bonds crossing an intact plane normal to a lattice axis, per m^2
  std::vector<std::string> layer_names;
  std::vector<uint64_t> layer_particles;
};
BodyGroups body_groups(const PdBody& b);
std::vector<size_t> particles_per_material(const PdBody& b);

struct BrokenBonds {
  uint64_t total = 0;                   // directed bonds, each bond counted from both ends
  std::vector<uint64_t> per_interface;  // the same for the bonds joining each interface's two materials
};
// One pass over the bond codes; only blocks of codes that hold a broken bond look up particles and
// partners (integer counts: the same for any number of threads).
BrokenBonds count_broken_bonds(const PdBody& b, const BodyGroups& g);
// The delaminated area of an interface with that many broken directed bonds: the area of a plane
// interface normal to a lattice axis whose crossing bonds are all broken (N / (2 n_A)).
double delaminated_area(uint64_t broken_directed, const BodyGroups& g);
// Mean damage (Eq. 7) of the particles of each layer (0 for a layer without particles).
std::vector<double> layer_mean_damage(const PdBody& b, const BodyGroups& g, const std::vector<double>& damage);

struct Sample {
  double time = 0, dt = 0;
  long step = 0;
  Energies energy;
  double external_work = 0;
  uint64_t broken_bonds = 0, damaged_particles = 0, removed_particles = 0;
  double mass_removed = 0;  // sum of m_i with damage > threshold (section 5, "mass loss")
  double mean_displacement = 0;
  double max_force = 0;                    // max over particles of |f_i| (N)
  double max_von_mises = 0;                // max over particles of the virial von Mises stress (Pa)
  Vec3 indenter_force;                     // of the body on all indenters (N)
  std::vector<uint64_t> interface_broken;  // per interface of BodyGroups: broken directed bonds
  std::vector<double> interface_area;      // per interface: delaminated_area (m^2)
  std::vector<double> layer_damage;        // per layer: mean damage
};

// Fills the fields, with the bond energy found on the way.
void compute_fields(const Simulation& sim, Fields& f);
// The scalar metrics of the state the fields were computed at.
Sample take_sample(const Simulation& sim, double damage_threshold, const Fields& f, const BodyGroups& g);

}  // namespace pdlee
