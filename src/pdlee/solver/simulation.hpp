#pragma once
// The System (PD body + DEM spheres) and the velocity-Verlet time loop (section 5 time settings).
#include <atomic>
#include <cstdint>
#include <vector>

#include "pdlee/dem/pd_contact.hpp"
#include "pdlee/dem/sphere.hpp"
#include "pdlee/pd/body.hpp"
#include "pdlee/pd/contact.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

struct System {
  PdBody body;
  std::vector<Sphere> spheres;
  double time = 0;
  long step = 0;
};

struct TimeStepInfo {
  double stable = 0;  // Silling-Askari
  double dt = 0;
  long steps = 0;
  const char* rule = "";  // which limit set dt
};

// Chooses the step: min(max_step, safety x stable), or the user's fixed step (refused when above
// the stable step unless allowed). Throws InputError naming time.step.
TimeStepInfo choose_time_step(const Scenario& sc, double stable);

class Simulation {
 public:
  explicit Simulation(const Scenario& sc);
  Simulation(const Scenario& sc, PdBody body);  // for tests that build or edit the body themselves

  void step();  // one velocity-Verlet step
  // Recomputes forces from the current state (after a caller edited u or v directly).
  void refresh_forces() { compute_forces(sys_.time); }
  // Force the body exerts on indenter k (N), and the indenters' potential energy (J), at the last force call.
  [[nodiscard]] const std::vector<Vec3>& indenter_forces() const { return indenter_force_; }
  [[nodiscard]] double indenter_energy() const { return indenter_energy_; }
  Energies energies() const;
  Energies energies(double known_bond_energy) const;  // when an observer already summed the bonds
  [[nodiscard]] double external_work() const { return external_work_; }

  System& system() { return sys_; }
  const System& system() const { return sys_; }
  PdBody& body() { return sys_.body; }
  const PdBody& body() const { return sys_.body; }
  const TimeStepInfo& time_step() const { return ts_; }
  void set_dt(double dt) { ts_.dt = dt; }
  [[nodiscard]] uint64_t broken_this_run() const { return broken_total_; }
  [[nodiscard]] const ShortRangeContact& contact() const { return contact_; }
  const Scenario& scenario() const { return sc_; }

 private:
  void setup();
  void compute_forces(double t);
  void indenter_forces_at(double t);
  const Scenario& sc_;
  System sys_;
  ShortRangeContact contact_;
  SpherePdContact sphere_contact_;
  TimeStepInfo ts_;
  std::vector<uint32_t> clamped_;
  std::vector<uint32_t> driven_;
  std::vector<Vec3> driven_v_;
  std::vector<std::array<bool, 3>> driven_mask_;
  double external_work_ = 0;
  std::vector<Vec3> indenter_force_;
  double indenter_energy_ = 0, indenter_power_ = 0;
  uint64_t broken_total_ = 0;
  bool bonds_exist_ = false;  // pd.failure: lammps: false during the set-up force call
};

}  // namespace pdlee
