#pragma once
// The System (PD body + DEM spheres) and the velocity-Verlet time loop (section 5 time settings).
#include <atomic>
#include <cstdint>
#include <limits>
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
  double stable = 0;      // Silling-Askari
  double dt = 0;          // the step: the current one once the run is under way
  long steps = 0;         // steps to time.end at the first step (with spheres the step adapts: an estimate)
  const char* rule = "";  // which limit set dt
};

// Chooses the step: min(max_step, safety x stable), or the user's fixed step (refused when above
// the stable step unless allowed). Throws InputError naming time.step.
TimeStepInfo choose_time_step(const Scenario& sc, double stable);
// Whether the step adapts during the run (grains and no fixed time.step): then TimeStepInfo::steps
// is an estimate.
bool time_step_adapts(const Scenario& sc);

class Simulation {
 public:
  explicit Simulation(const Scenario& sc);
  Simulation(const Scenario& sc, PdBody body);  // for tests that build or edit the body themselves

  // One velocity-Verlet step, never past t_end. With spheres and no fixed time.step the step adapts
  // (section 5 time settings): min(max_step, safety x stable, contact limit) at every step
  // (time.adaptive: paper), or safety x stable while no sphere is in or near contact (contact_aware).
  void step(double t_end = std::numeric_limits<double>::infinity());
  // The contact limit: the shortest closed-form Hertz contact duration of any sphere at its current
  // speed (against the stiffest target material, walls and the other spheres) over time.steps_per_contact.
  [[nodiscard]] double contact_limit() const;
  [[nodiscard]] bool contact_near() const;  // a sphere touches something or could within the next free step
  [[nodiscard]] const SpherePdContact& sphere_contact() const { return sphere_contact_; }
  // Per PD particle: the largest magnitude of the spheres' contact force so far (N); empty without spheres.
  [[nodiscard]] const std::vector<double>& max_contact_force() const { return max_contact_force_; }
  // The largest values on one particle at the last step: |f_i| (N) and the bond-virial von Mises
  // stress (Pa), both with track_peaks only (0 otherwise), and |sphere contact force| (N), always.
  // Taken every step, so that a run's peak does not depend on which steps the outputs sample.
  struct StepPeaks {
    double force = 0, von_mises = 0, contact_force = 0;
  };
  void track_peaks(bool on) { track_peaks_ = on; }
  [[nodiscard]] const StepPeaks& step_peaks() const { return step_peaks_; }
  // The clamped particles and those with a prescribed velocity (target.boundary).
  [[nodiscard]] const std::vector<uint32_t>& clamped() const { return clamped_; }
  [[nodiscard]] const std::vector<uint32_t>& driven() const { return driven_; }
  // Per impactor: the predicted first contact point with the undeformed particles (aimed ones).
  [[nodiscard]] const std::vector<Vec3>& aim_contact_points() const { return aim_contact_; }
  // Recomputes forces from the current state (after a caller edited u or v directly).
  void refresh_forces() { compute_forces(sys_.time); }
  // Force the body exerts on indenter k (N), and the indenters' potential energy (J), at the last force call.
  [[nodiscard]] const std::vector<Vec3>& indenter_forces() const { return indenter_force_; }
  [[nodiscard]] double indenter_energy() const { return indenter_energy_; }
  // How often the indenters' near lists were rebuilt by a scan over all particles.
  [[nodiscard]] size_t indenter_scans() const { return indenter_scans_; }
  Energies energies() const;
  // when an observer already summed the bonds (and, unless NaN, the crushed bonded pairs'
  // repulsion energy, observe_bonds)
  Energies energies(double known_bond_energy,
                    double known_bonded_contact = std::numeric_limits<double>::quiet_NaN()) const;
  [[nodiscard]] double external_work() const { return external_work_; }
  // the kinetic energy the absorbing boundaries took out of the body so far
  [[nodiscard]] double absorbed_energy() const { return absorbed_energy_; }
  [[nodiscard]] size_t sponge_particles() const { return sponge_.size(); }

  System& system() { return sys_; }
  const System& system() const { return sys_; }
  PdBody& body() { return sys_.body; }
  const PdBody& body() const { return sys_.body; }
  const TimeStepInfo& time_step() const { return ts_; }
  [[nodiscard]] bool adaptive() const { return adaptive_; }  // time_step_adapts
  void set_dt(double dt) { ts_.dt = dt; }
  [[nodiscard]] uint64_t broken_this_run() const { return broken_total_; }
  // How far the fastest particle or grain moved in the last step (m): the guards' bound (solver/run.cpp).
  [[nodiscard]] double last_motion() const { return last_motion_; }
  // Wall time spent in each part of the steps so far (summary.json timing.phases_s).
  struct PhaseTimes {
    double bonds = 0, short_range_contact = 0, indenters = 0, spheres = 0, integrate = 0;
  };
  [[nodiscard]] const PhaseTimes& phase_times() const { return phases_; }
  [[nodiscard]] const ShortRangeContact& contact() const { return contact_; }
  const Scenario& scenario() const { return sc_; }
  // The whole state a later step reads (the body's particles and bonds, the grains, the contact
  // lists and histories, the step controller, the energy books), for checkpoints: a Simulation
  // built from the same scenario that reads it back continues bit for bit as this one would.
  // What set-up derives from the scenario alone (constants, tiles, constraints) is not written.
  void state(class StateArchive& a);

 private:
  void setup();
  void apply_initial_conditions();  // initial velocity fields, then boundary conditions
  void add_spheres();
  void refuse_starting_overlaps() const;  // the DEM grains, aimed ones at the particles' envelope
  // moved: a bound on how far any particle moved since the last call (negative: unknown);
  // then_kick > 0: called by a step, whose first half kick has cleared the forces; ends with the
  // second half kick v += then_kick f / m (in the bond kernel's region)
  void compute_forces(double t, double moved = -1, double then_kick = 0);
  void indenter_forces_at(double t, double moved);
  const Scenario& sc_;
  System sys_;
  ShortRangeContact contact_;
  SpherePdContact sphere_contact_;
  TimeStepInfo ts_;
  double dt_base_ = 0, dt_free_ = 0;  // the step without the contact limit; the free-flight step (contact_aware)
  bool adaptive_ = false;
  std::vector<int> target_materials_;  // PD and wall materials a sphere may hit
  std::vector<int> sphere_material_;
  std::vector<Vec3> aim_contact_;
  std::vector<double>
      max_contact_force_;  // per impactor: where an aimed one will first touch the particles (else its start)
  std::vector<uint32_t> clamped_;
  // absorbing boundaries: the sponge particles and their damping rates (1/s)
  std::vector<uint32_t> sponge_;
  std::vector<double> sponge_rate_;
  std::vector<double> sponge_factor_;  // exp(-rate dt) for sponge_dt_ (the step changes rarely)
  double sponge_dt_ = -1;
  double absorbed_energy_ = 0;
  std::vector<uint32_t> driven_;
  std::vector<Vec3> driven_v_;
  std::vector<std::array<bool, 3>> driven_mask_;
  double external_work_ = 0;
  std::vector<Vec3> indenter_force_;
  double indenter_energy_ = 0, indenter_power_ = 0;
  // Per indenter, the particles that were within its radius + skin of indenter_near_center_ at the
  // last scan, ascending; indenter_drift_ bounds how far any particle has moved since.
  std::vector<std::vector<uint32_t>> indenter_near_;
  std::vector<Vec3> indenter_near_center_;
  double indenter_drift_ = 0;
  size_t indenter_scans_ = 0;
  uint64_t broken_total_ = 0;
  double last_motion_ = 0;
  PhaseTimes phases_;
  bool bonds_exist_ = false;  // pd.failure: lammps: false during the set-up force call
  bool track_peaks_ = false;
  StepPeaks step_peaks_;
  std::vector<double> stress6_, peak_slots_;  // the kernel's virial sums (6 n); per thread: max |f|^2, max von Mises
};

}  // namespace pdlee
