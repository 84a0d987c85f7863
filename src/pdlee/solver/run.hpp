#pragma once
// Runs a scenario end to end: build, the time loop and its observers (solver/observers/: time
// series, snapshots, pictures, impactor log, summary, console), Ctrl-C handling.
#include <atomic>
#include <string>

#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct RunOptions {
  std::string output_dir;  // default results/<name>
  bool quiet = false;
  enum class Progress { Auto, Bar, Lines, None } progress = Progress::Auto;
  std::string state_file;  // binary final state (positions, velocities, bond states) if set
  bool write_images = true;
};

struct RunResult {
  int exit_code = 0;
  std::string output_dir;
  std::string status;  // completed, interrupted, numerical_failure
};

// Set by the SIGINT handler; the loop stops at the end of the current step.
extern std::atomic<bool> g_stop_requested;
void install_interrupt_handler();

RunResult run_scenario(const Scenario& sc, const RunOptions& opt);

// Derived values as YAML text (appended to resolved.yaml and printed by `pdlee check`). ts: the
// run's first step (started), or choose_time_step's, which an adapting step changes before the
// first step (the grains' contact limit, contact_aware's free-flight step): then dt_base.
std::string derived_yaml(const Scenario& sc, const struct PdBody& b, const struct TimeStepInfo& ts, bool started);

}  // namespace pdlee
