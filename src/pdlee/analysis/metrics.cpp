#include "pdlee/analysis/metrics.hpp"

#include <cmath>

#include "pdlee/core/parallel.hpp"

namespace pdlee {

double compute_fields(const Simulation& sim, Fields& f) {
  const PdBody& b = sim.body();
  const BondedContact bonded = sim.contact().bonded();
  const double bond = observe_bonds(b, sim.scenario().pd.compression, f.damage, f.stress6, f.von_mises,
                                    sim.contact().bonded_by_kernel() ? &bonded : nullptr, &f.bonded_contact_energy);
  f.displacement_magnitude.resize(b.n);
  f.force_magnitude.resize(b.n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    f.displacement_magnitude[i] = std::sqrt(b.u[0][i] * b.u[0][i] + b.u[1][i] * b.u[1][i] + b.u[2][i] * b.u[2][i]);
    f.force_magnitude[i] = std::sqrt(b.f[0][i] * b.f[0][i] + b.f[1][i] * b.f[1][i] + b.f[2][i] * b.f[2][i]);
  }
  return bond;
}

Sample take_sample(const Simulation& sim, double threshold, Fields& f) {
  const PdBody& b = sim.body();
  const double bond = compute_fields(sim, f);
  Sample s;
  s.time = sim.system().time;
  s.step = sim.system().step;
  s.dt = sim.time_step().dt;
  s.energy = sim.energies(bond, f.bonded_contact_energy);
  s.external_work = sim.external_work();
  s.broken_bonds = broken_bond_count(b);
  for (size_t i = 0; i < b.n; ++i) {
    if (f.damage[i] > 0) ++s.damaged_particles;
    if (f.damage[i] > threshold) {
      ++s.removed_particles;
      s.mass_removed += b.mass[i];
    }
    s.max_force = std::max(s.max_force, f.force_magnitude[i]);
    s.max_von_mises = std::max(s.max_von_mises, f.von_mises[i]);
  }
  s.mean_displacement = deterministic_sum(b.n, [&](size_t i) { return f.displacement_magnitude[i]; }) / double(b.n);
  return s;
}

}  // namespace pdlee
