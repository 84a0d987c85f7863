#pragma once
// Observers: per-particle fields and scalar metrics read from the state, never changing it.
#include <cstdint>
#include <vector>

#include "pdlee/solver/simulation.hpp"

namespace pdlee {

struct Fields {
  std::vector<double> damage, stress6, von_mises, displacement_magnitude, force_magnitude;  // stress6: component c of particle i at c n + i
  double bonded_contact_energy = 0;  // the crushed bonded pairs' repulsion (observe_bonds; NaN: not summed)
};

struct Sample {
  double time = 0, dt = 0;
  long step = 0;
  Energies energy;
  double external_work = 0;
  uint64_t broken_bonds = 0, damaged_particles = 0, removed_particles = 0;
  double mass_removed = 0;     // sum of m_i with damage > threshold (section 5, "mass loss")
  double mean_displacement = 0;
  double max_force = 0;        // max over particles of |f_i| (N)
  double max_von_mises = 0;    // max over particles of the virial von Mises stress (Pa)
};

// Fills the fields; returns the bond energy found on the way.
double compute_fields(const Simulation& sim, Fields& f);
Sample take_sample(const Simulation& sim, double damage_threshold, Fields& f);

}  // namespace pdlee
