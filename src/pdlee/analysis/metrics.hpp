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

class StateArchive;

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
  // Filled by the Sampler (observers/observer.cpp), which keeps what they need between rows:
  double max_contact_force = 0;  // max over particles of |sphere contact force| at this step (N)
  // The run's peaks up to this row, taken at every step (Simulation::StepPeaks) and at the rows
  double peak_force = 0, peak_von_mises = 0, peak_contact_force = 0;
  double mean_displacement_free = 0;          // mean |u_i| over the particles neither clamped nor driven
  double mean_displacement_free_average = 0;  // its time average over metrics.average_window so far
  double detached_mass = 0;                   // detached_fragments
  uint64_t detached_particles = 0;
  double crater_depth = 0;  // crater_depth
  // mass_removed over the grains' total mass (section 3.2's erosion rate, Fig. 6; 0 without grains)
  double erosion_ratio = 0;
  // Over the attached particles: neither clamped nor driven nor in a detached fragment (the
  // fragments of the last recount) nor removed (damage above the threshold)
  double mean_displacement_attached = 0;        // mean |u_i|
  double kinetic_energy_attached = 0;           // sum of m_i |v_i|^2 / 2 (the dynamics' masses)
  double mean_displacement_free_projected = 0;  // projected_free_displacement to time.end
};
void state(StateArchive& a, Sample& s);  // (checkpoints)

// The mass a metric gives particle i (metrics.mass): its mass in the dynamics, rho V or rho pi/6 V.
class MetricMass {
 public:
  explicit MetricMass(const Simulation& sim);
  [[nodiscard]] double operator()(size_t i) const {
    return per_volume_.empty() ? b_.mass[i] : per_volume_[b_.material[i]] * b_.volume[i];
  }

 private:
  const PdBody& b_;
  std::vector<double> per_volume_;  // per material; empty: the dynamics' mass
};

// The mean |u_i| over the `free` particles with constrained[i] == 0 (0 without any).
double mean_free_displacement(const PdBody& b, const std::vector<uint8_t>& constrained, size_t free);
// The mean |u_i| over the particles with in[i] != 0 (0 without any), and their kinetic energy.
double mean_displacement_of(const PdBody& b, const std::vector<uint8_t>& in);
double kinetic_energy_of(const PdBody& b, const std::vector<uint8_t>& in);
// The broken directed bonds in the rows of the particles with in[i] != 0 (a bond between two of
// them counts twice, one to a particle outside once).
uint64_t broken_bonds_of(const PdBody& b, const std::vector<uint8_t>& in);

// Fragments no longer bonded to the body: the connected components over the intact bonds; the
// body is every component that holds an anchor (a clamped or driven particle) or, without anchors,
// the largest one (most particles; of two as large, the one holding the lower index). The rest is
// detached (a particle that never had a bond is a fragment of its own).
struct Detached {
  uint64_t particles = 0;
  double mass = 0;
};
// in_body (if given) is set to 1 for the body's particles and 0 for the fragments'; fragment_of
// (if given) to the fragment of each detached particle, 0, 1, ... in the order of their lowest
// particle, and UINT32_MAX for the body's.
Detached detached_fragments(const PdBody& b, const std::vector<uint8_t>& anchor, const MetricMass& mass,
                            std::vector<uint8_t>* in_body = nullptr, std::vector<uint32_t>* fragment_of = nullptr);

// The mean |u_i| over the particles with constrained[i] == 0 as it will be `ahead` seconds on if
// every fragment (fragment_of) in free flight flies on at its centre-of-mass velocity (its mass the
// dynamics') and the rest stays where it is: mean_free_displacement then. In free flight: the net
// force on the fragment (b.f summed; its bonds' forces cancel) is zero to rounding (1e-9 of the
// sum of the |f| components), and its centre of mass has moved at least a spacing from its place
// and moves on the way it went (U . V > 0). Any other fragment (a loose particle rattling in the
// crater, one heading back into the body, debris against debris) is taken to stay.
double projected_free_displacement(const PdBody& b, const std::vector<uint8_t>& constrained, size_t free,
                                   const std::vector<uint32_t>& fragment_of, double ahead);

// The crater: the particles with damage above the threshold that are joined (through their
// reference families, bonds broken or not) by such particles to one within a spacing of the impact
// surface (PdBody::depth < spacing). Its depth is the largest depth of such a particle below the
// undeformed impact surface (along the inward normal, PdBody::depth) plus half a spacing, the
// bottom of the particle's cell: k damaged lattice layers under a plane surface give k spacings.
// 0 without a crater.
double crater_depth(const PdBody& b, const std::vector<double>& damage, double threshold);

// Fills the fields, with the bond energy found on the way.
void compute_fields(const Simulation& sim, Fields& f);
// The scalar metrics of the state the fields were computed at.
Sample take_sample(const Simulation& sim, double damage_threshold, const Fields& f, const BodyGroups& g);

}  // namespace pdlee
