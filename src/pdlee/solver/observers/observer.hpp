#pragma once
// The run's observers: what run_scenario's loop calls to write the outputs. Each observer is one
// file of this folder (time series, snapshots, pictures, impactor log, state file, summary,
// console); they read the simulation and never change it, so adding one cannot change the physics.
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdlee/analysis/metrics.hpp"
#include "pdlee/core/archive.hpp"
#include "pdlee/solver/observers/columns.hpp"
#include "pdlee/solver/observers/settle.hpp"
#include "pdlee/solver/run.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {

using Clock = std::chrono::steady_clock;

// The per-particle fields and the time-series sample of the current step, each computed at most
// once per step, whichever observer asks first (the fields are a pass over all bonds).
// It also keeps what the rows need between them: the peaks of every step (step(), after each step;
// the simulation takes them in its force call once track_peaks is on), the time average of the free
// particles' mean displacement over the last metrics.average_window of the run, and the fragments
// (recounted only when bonds broke since the last row: bonds do not heal) with the attached set
// they leave (mean_displacement_attached, kinetic_energy_attached, the settle watch).
class Sampler {
 public:
  Sampler(Simulation& sim, double damage_threshold);
  const Fields& fields();
  const Sample& take_row();  // a time-series row of the current step (after fields())
  void step();               // after every step, before its row (if any)
  void step_peaks();         // the step's peaks (metrics.peaks: every_step)
  [[nodiscard]] const Sample& last_row() const { return last_; }
  [[nodiscard]] const BodyGroups& groups() const { return groups_; }
  // The attached particles: neither clamped nor driven nor in a detached fragment nor removed
  // (damage above the threshold) (1, else 0), as of the last count of the fragments (at a row
  // where bonds broke).
  const std::vector<uint8_t>& attached();
  // Goes up by one whenever a count changed the attached set.
  [[nodiscard]] uint64_t attached_version() const { return attached_version_; }
  // The largest kinetic_energy_attached of the rows so far (J).
  [[nodiscard]] double peak_kinetic_energy_attached() const { return peak_kinetic_attached_; }
  void state(StateArchive& a);  // what it keeps between rows (checkpoints)

 private:
  void count_fragments();
  const Simulation& sim_;
  double threshold_;
  BodyGroups groups_;
  Fields fields_;
  Sample last_;
  long fields_step_ = -1;
  std::vector<uint8_t> constrained_;  // clamped or driven: excluded from the free mean, the body's anchors
  size_t free_ = 0;                   // the particles that are not
  double peak_force_ = 0, peak_von_mises_ = 0, peak_contact_force_ = 0;
  double window_start_ = 0, window_integral_ = 0, window_time_ = 0;  // of mean_displacement_free
  // time.stop_when: settled: the run's length is not known in advance, so mean_displacement_free's
  // integral over the run so far is kept at every step (the window is the last average_window of
  // the run as it ran): the steps' end times and the integral up to each
  bool window_of_run_ = false;
  std::vector<double> run_times_, run_integral_;
  uint64_t detached_broken_ = UINT64_MAX;  // broken bonds at the last count of the fragments (none yet)
  Detached detached_;
  std::vector<uint8_t> attached_;
  std::vector<uint32_t> fragment_of_;  // detached_fragments
  uint64_t attached_version_ = 0;
  double peak_kinetic_attached_ = 0;
};

struct OutputFile {
  std::string label, path, note;  // as the console lists it: "series", "DIR/timeseries.csv", ""
};

// What the observers share: the simulation, the sampler, the columns, the run's state and the
// files written so far.
struct Run {
  Run(const Scenario& scenario, const RunOptions& options);
  const Scenario& sc;
  const RunOptions& opt;
  const std::string dir;
  const Clock::time_point started;  // before the build
  Simulation sim;
  const TimeStepInfo start_step;  // as chosen for the first step (sim.time_step() follows the run)
  const double build_s;
  // (timings are of this process: a resumed run's count from the resume)
  double loop_s = 0;    // in Simulation::step
  double settle_s = 0;  // in SettleWatch::step (part of observers_s)
  Sampler sampler;
  SettleWatch settle;                                    // time.stop_when: settled (and when the run settled)
  const std::vector<Column> columns;                     // of the time series, for this body's interfaces and layers
  std::string status = "running";                        // then completed, interrupted, numerical_failure
  std::string stop_reason;                               // time_end, settled, interrupted, numerical_failure
  bool last_step = false, stop = false, failed = false;  // of the step just taken; failed: a guard tripped
  // The guards (solver/run.cpp): what tripped and its likely cause; the energy balance so far
  std::string failure, failure_cause;
  struct EnergyBalance {
    bool started = false;
    double initial = 0, scale = 0, largest_gain = 0;  // J; the gain is E - E_0 - W
    double floor = 0;                                 // round-off: below it no gain counts (J)
    void state(StateArchive& a) { a(started, initial, scale, largest_gain, floor); }
  } balance;
  std::vector<OutputFile> files;
  std::vector<std::string> notes;        // lines the console prints after the outcome (the grains' rebound)
  long resumed_from = -1;                // the checkpoint's step when resumed (--resume), else -1
  std::string resumed_path;              // and its file
  std::vector<std::string> checkpoints;  // written by this process, in order
  double checkpoint_s = 0;               // writing them
  double earlier_wall_s = 0;             // resumed: the earlier processes' wall time up to the checkpoint

  [[nodiscard]] long step() const { return sim.system().step; }
  [[nodiscard]] double ns_per_bond_step() const;
  // dir/name, created on first use (no empty folders for outputs that were not asked for)
  std::string subdir(const std::string& name) const;
};

// start: before the first step (the initial row follows); after_step: after every step, before
// its row, true to have a row taken at this step (the impact records take the state at the steps
// where grains first touch); step: after every step, once the row (if any) is taken; row: at each
// time-series row; finish: after the last step, in list order; summarize: its part of summary.json
// (the summary observer asks every observer); state: what it keeps between steps, for checkpoints,
// both ways (core/archive.hpp): a resumed run reads it instead of calling start, and the observer
// continues its files where the checkpoint left them.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void start(Run&) {}
  virtual bool after_step(Run&) { return false; }
  virtual void step(Run&) {}
  virtual void row(Run&) {}
  virtual void finish(Run&) {}
  virtual void summarize(const Run&, nlohmann::ordered_json&) const {}
  virtual void state(Run&, StateArchive&) {}
};
using Observers = std::vector<std::unique_ptr<Observer>>;

std::unique_ptr<Observer> make_timeseries_observer();
std::unique_ptr<Observer> make_snapshot_observer();
std::unique_ptr<Observer> make_image_observer();
std::unique_ptr<Observer> make_impactor_observer();
std::unique_ptr<Observer> make_state_file_observer();
std::unique_ptr<Observer> make_summary_observer(const Observers& all);
std::unique_ptr<Observer> make_console_observer();

}  // namespace pdlee
