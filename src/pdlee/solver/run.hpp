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
  // Checkpoints (io/checkpoint.hpp) in OUT/checkpoint/: every checkpoint_steps steps (0: not by
  // steps) and every checkpoint_minutes of wall time (0: not by time), and when a signal stops the
  // run; the newest checkpoint_keep are kept, and all are removed once the run completes.
  bool checkpoints = true;
  long checkpoint_steps = 0;
  double checkpoint_minutes = 10;
  int checkpoint_keep = 2;
  // Continue the run in output_dir from its newest readable checkpoint (which must have been
  // written for the same resolved scenario) instead of starting it.
  bool resume = false;
  // Start a run in a folder that holds an interrupted run with a checkpoint (otherwise refused:
  // --resume continues it).
  bool overwrite = false;
  // Run what the preflight finds far beyond the usual (solver/preflight.hpp), or above the
  // available memory, instead of refusing it.
  bool yes = false;
};

// The run's folder: output_dir, or results/<name>.
std::string run_dir(const Scenario& sc, const RunOptions& opt);
// DIR/summary.json says the run completed (a running or interrupted run's says otherwise).
bool summary_says_completed(const std::string& dir);

struct RunResult {
  int exit_code = 0;
  std::string output_dir;
  std::string status;                  // completed, interrupted, numerical_failure
  std::string failure, failure_cause;  // numerical_failure: which guard tripped, and the likely cause
};

// Set by the SIGINT and SIGTERM handler; the loop stops at the end of the current step (a second
// signal ends the process at once: every file on disk is whole, written atomically or row by row).
extern std::atomic<bool> g_stop_requested;
void install_interrupt_handler();

RunResult run_scenario(const Scenario& sc, const RunOptions& opt);

// Derived values as YAML text (appended to resolved.yaml and printed by `pdlee check`). ts: the
// run's first step (started), or choose_time_step's, which an adapting step changes before the
// first step (the grains' contact limit, contact_aware's free-flight step): then dt_base.
std::string derived_yaml(const Scenario& sc, const struct PdBody& b, const struct TimeStepInfo& ts, bool started);

}  // namespace pdlee
