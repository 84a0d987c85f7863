#include "pdlee/solver/run.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <omp.h>

#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/version.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/io/vtu.hpp"
#include "pdlee/solver/observers/observer.hpp"
#include "pdlee/solver/preflight.hpp"

namespace pdlee {

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};

// SIGINT (Ctrl-C) and SIGTERM (a cluster's time limit, `kill`): finish the step, write every file,
// exit 128 + the signal.
extern "C" void pdlee_on_sigint(int sig) {
  if (g_stop_requested.exchange(true)) _exit(128 + sig);  // the second: at once
  g_stop_signal.store(sig);
}

std::atomic<bool> g_threads_requested{true};  // (true: a request made before the handler is read at the first step)

extern "C" void pdlee_on_sigusr1(int) { g_threads_requested.store(true); }

void install_interrupt_handler() {
  std::signal(SIGINT, pdlee_on_sigint);
  std::signal(SIGTERM, pdlee_on_sigint);
  std::signal(SIGUSR1, pdlee_on_sigusr1);
}

namespace {

// SIGUSR1 asks the run to take the thread count in OUT/.threads from its next step on: `pdlee
// study` hands the cores of finished cases to those still running. The answers do not depend on
// the thread count (tests/cli/test_determinism.py), so a change mid-run changes only the speed.
void take_thread_request(const std::string& dir) {
  if (!g_threads_requested.exchange(false)) return;
  std::ifstream f(dir + "/.threads");
  int n = 0;
  if (f >> n && n >= 1 && n <= 4096 && n != omp_get_max_threads()) omp_set_num_threads(n);
}

}  // namespace

namespace {

std::string num(double v) { return fmt::format("{:.10g}", v); }

void emit_pairs(YAML::Emitter& e, const PdBody& b) {
  e << YAML::Key << "pairs" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : b.derived) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << d.name;
    e << YAML::Key << "micromodulus" << YAML::Value << num(d.micromodulus);
    e << YAML::Key << "critical_stretch" << YAML::Value << num(d.critical_stretch);
    if (std::isfinite(d.yield_stretch))
      e << YAML::Key << "compressive_yield_stretch" << YAML::Value << num(d.yield_stretch);
    e << YAML::Key << "effective_youngs_modulus" << YAML::Value << num(d.effective_youngs_modulus);
    e << YAML::Key << "effective_fracture_energy" << YAML::Value << num(d.effective_fracture_energy);
    if (d.input_fracture_energy > 0)
      e << YAML::Key << "input_fracture_energy" << YAML::Value << num(d.input_fracture_energy);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

// When the time series takes a row: every 1/100 of the run time, but at most every 5 steps (a
// sample is a pass over all bonds), and every 20 steps while a grain is in contact (the peaks of
// force and stress per particle happen then and last a few microseconds); every
// output.timeseries_interval steps instead when that is set.
class RowClock {
 public:
  explicit RowClock(const Scenario& sc)
      : every_(sc.output.timeseries_interval), row_time_(sc.time.end / 100), next_(row_time_) {}
  [[nodiscard]] bool due(const Simulation& sim) const {
    const long s = sim.system().step;
    const double t = sim.system().time;
    const bool in_contact = !sim.system().spheres.empty() && sim.sphere_contact().active() > 0;
    if (every_ > 0) return s % every_ == 0;
    return (t >= next_ * (1 - 1e-12) && s - last_ >= 5) || (in_contact && s - last_ >= 20);
  }
  void taken(const Simulation& sim) {
    last_ = sim.system().step;
    while (next_ <= sim.system().time * (1 + 1e-12)) next_ += row_time_;
  }
  void state(StateArchive& a) { a(next_, last_); }

 private:
  long every_;
  double row_time_, next_;
  long last_ = 0;
};

// The likely cause of a tripped guard, for its message: a step the user forced above the stable
// one, else a step too long for what the run holds.
std::string likely_cause(const Run& run) {
  const TimeStepInfo& ts = run.start_step;
  if (ts.dt > ts.stable * (1 + 1e-9))
    return fmt::format(
        "the step {:.4g} s is {:.3g} times the stable step {:.4g} s (time.allow_unstable_step): use "
        "at most {:.4g} s",
        ts.dt, ts.dt / ts.stable, ts.stable, ts.stable);
  return "a step too long for the stiffest material or contact (lower time.safety or time.max_step, raise "
         "time.steps_per_contact), a material too soft or light for the loads it takes, or grains started "
         "overlapping";
}

void fail(Run& run, std::string what) {
  if (run.failed) return;
  run.failed = true;
  run.failure = std::move(what);
  run.failure_cause = likely_cause(run);
}

// The guards, at every row: the state is finite, and the energy balance holds: the total energy
// (kinetic + stored + released + dissipated + absorbed) exceeds the initial energy plus the work of
// the constraints and indenters by at most time.energy_tolerance of the larger of the two (so far).
void guard_row(Run& run, const Sample& s) {
  const double total = s.energy.total();
  if (!std::isfinite(total) || !std::isfinite(s.external_work)) {
    fail(run, fmt::format("the state became non-finite at step {} (t = {:.4g} s)", s.step, s.time));
    return;
  }
  auto& b = run.balance;
  if (!b.started) {
    b.started = true;
    b.initial = total;
  }
  b.scale = std::max({b.scale, std::abs(b.initial), std::abs(s.external_work)});
  const double gain = total - b.initial - s.external_work;
  b.largest_gain = std::max(b.largest_gain, gain);
  const double tol = run.sc.time.energy_tolerance;
  // (gains below the kinetic energy of the whole body at 1 um/s are round-off: a body at rest)
  if (b.floor == 0)
    for (size_t i = 0; i < run.sim.body().n; ++i) b.floor += 0.5e-12 * run.sim.body().mass[i];
  if (tol > 0 && gain > tol * b.scale && gain > b.floor)
    fail(run, fmt::format("the energy grew by {:.4g} J at step {} (t = {:.4g} s), {:.3g} times the tolerance "
                          "(time.energy_tolerance {:g} of {:.4g} J, the larger of the initial energy and the work "
                          "done on the body)",
                          gain, s.step, s.time, gain / (tol * b.scale), tol, b.scale));
}

// After every step: no particle or grain moved more than half a spacing in it. A stable step keeps
// the fastest wave within a spacing per step, and matter moves far slower than its waves.
void guard_step(Run& run) {
  const double moved = run.sim.last_motion(), bound = 0.5 * run.sim.body().spacing;
  if (!(moved <= bound))
    fail(run, fmt::format("a particle or grain moved {:.3g} spacings in step {} (t = {:.4g} s); the bound is 0.5",
                          moved / run.sim.body().spacing, run.step(), run.sim.system().time));
}

void take_row(Run& run, const Observers& obs) {
  const Sample& s = run.sampler.take_row();
  if (run.sc.time.stop_when_settled) run.settle.row(run.sim, run.sampler);
  guard_row(run, s);
  for (const auto& o : obs) o->row(run);
}

Observers make_observers() {
  Observers obs;
  obs.push_back(make_timeseries_observer());
  obs.push_back(make_impactor_observer());
  obs.push_back(make_snapshot_observer());
  obs.push_back(make_image_observer());
  obs.push_back(make_state_file_observer());
  obs.push_back(make_summary_observer(obs));  // after the others: it asks each for its part
  obs.push_back(make_console_observer());     // last: lists every file written
  return obs;
}

// The run's state in one list, for writing a checkpoint and for reading it back (core/archive.hpp):
// the simulation, the sampler, the settle watch, the row clock and every observer, in order.
void run_state(Run& run, RowClock& clock, const Observers& obs, StateArchive& a) {
  a.tag("pdlee_run");
  uint8_t images = run.opt.write_images;
  a(images);
  if (a.reading() && images != uint8_t(run.opt.write_images))
    throw CheckpointError(std::string("the run was started ") + (images ? "with" : "without") +
                          " pictures: resume it " + (images ? "without" : "with") + " --no-images");
  // (summary.json's timing is of this process; a resumed run's reports the earlier ones' wall time)
  double wall = run.earlier_wall_s + std::chrono::duration<double>(Clock::now() - run.started).count();
  a(wall, clock, run.balance);
  if (a.reading()) run.earlier_wall_s = wall;
  run.sim.state(a);
  run.sampler.state(a);
  run.settle.state(a);
  for (const auto& o : obs) o->state(run, a);
  a.tag("end");
}

// When checkpoints are written: every checkpoint_steps steps, every checkpoint_minutes of wall
// time, and at a signal's stop; never after a non-finite row (the last good ones stay) nor at the
// last step (a completed run needs none).
class Checkpointer {
 public:
  explicit Checkpointer(const RunOptions& o) : o_(o), last_(Clock::now()) {}
  void after_step(Run& run, RowClock& clock, const Observers& obs, bool stop) {
    if (!o_.checkpoints || run.failed || run.last_step) return;
    const bool by_steps = o_.checkpoint_steps > 0 && run.step() % o_.checkpoint_steps == 0;
    const bool by_time = o_.checkpoint_minutes > 0 &&
                         std::chrono::duration<double>(Clock::now() - last_).count() >= 60 * o_.checkpoint_minutes;
    if (!(stop || by_steps || by_time)) return;
    const auto t0 = Clock::now();
    std::string payload;
    StateArchive a(&payload);
    run_state(run, clock, obs, a);
    run.checkpoints.push_back(write_checkpoint(run.dir, run.step(), run.sim.system().time, run.sc.resolved_yaml,
                                               payload, o_.checkpoint_keep));
    last_ = Clock::now();
    run.checkpoint_s += std::chrono::duration<double>(last_ - t0).count();
  }

 private:
  const RunOptions& o_;
  Clock::time_point last_;
};

// --resume: the newest readable checkpoint of the run's folder, read back into the freshly built
// run (which must be of the same scenario), in place of the start.
void resume(Run& run, RowClock& clock, const Observers& obs) {
  LoadedCheckpoint c = read_checkpoint(run.dir, run.sc.resolved_yaml);
  for (const auto& s : c.skipped) fmt::print(stderr, "pdlee: warning: skipped {}\n", s);
  StateArchive a(c.payload);
  run_state(run, clock, obs, a);
  if (!a.at_end()) throw CheckpointError(c.info.path + ": bytes left over after the run's state");
  run.resumed_from = run.step();
  run.resumed_path = c.info.path;
  run.files.push_back({"resolved", run.dir + "/resolved.yaml", "(runs again as is)"});
}

// The outputs a run writes into its folder (the console lists them; nothing else is removed).
constexpr const char* kOutputFiles[] = {"summary.json",  "timeseries.csv", "impactors.csv",
                                        "resolved.yaml", "run.pvd",        "grains.pvd"};
constexpr const char* kOutputDirs[] = {"snapshots", "images", "checkpoint"};

// A fresh run never mixes its files with an earlier run's: a folder that holds an interrupted run
// with a checkpoint is refused (it would be lost; --resume continues it, --overwrite starts
// again), any other earlier run's outputs are removed first.
void prepare_dir(const Scenario& sc, const RunOptions& opt) {
  const std::string dir = run_dir(sc, opt);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(dir + "/resolved.yaml", ec) && !fs::exists(dir + "/summary.json", ec)) return;
  const auto ck = checkpoint_files(dir);
  if (!ck.empty() && !opt.overwrite) {
    const bool done = summary_says_completed(dir);
    if (!done)
      throw InputError({"command line"}, opt.output_dir.empty() ? "scenario" : "--output",
                       fmt::format("{} holds an interrupted run with a checkpoint ({}): continue it with `pdlee run "
                                   "--resume {}`, or start it again with --overwrite",
                                   dir, fs::path(ck.front()).filename().string(), dir));
  }
  for (const char* f : kOutputFiles) fs::remove(dir + "/" + f, ec);
  for (const char* d : kOutputDirs) fs::remove_all(dir + "/" + d, ec);
  if (!opt.quiet) fmt::print("pdlee: replacing the earlier run in {}\n", dir);
}

// summary.json while the run goes on: a folder whose summary says `running` with no process
// behind it holds a run that was killed (its checkpoints, if any, continue it: --resume).
void write_running_summary(const Run& run) {
  nlohmann::ordered_json j;
  j["pdlee_version"] = kVersion;
  j["scenario"] = run.sc.name;
  j["status"] = "running";
  j["step"] = run.step();
  j["pid"] = static_cast<long>(getpid());
  j["note"] = "the run has not ended; if no process is running it, it was killed: pdlee run --resume " + run.dir;
  write_text_atomic(run.dir + "/summary.json", j.dump(2) + "\n");
}

void write_resolved(Run& run) {
  const std::string path = run.dir + "/resolved.yaml";
  write_text_atomic(path, "# Scenario as run by pdlee " + std::string(kVersion) +
                              ": every default filled in, SI units.\n" + run.sc.resolved_yaml + "\n" +
                              derived_yaml(run.sc, run.sim.body(), run.start_step, true));
  run.files.push_back({"resolved", path, "(runs again as is)"});
}

}  // namespace

bool summary_says_completed(const std::string& dir) {
  std::ifstream f(dir + "/summary.json");
  const auto j = nlohmann::json::parse(f, nullptr, false);
  return !j.is_discarded() && j.is_object() && j.value("status", "") == "completed";
}

std::string run_dir(const Scenario& sc, const RunOptions& opt) {
  return opt.output_dir.empty() ? "results/" + sc.name : opt.output_dir;
}

std::string derived_yaml(const Scenario& sc, const PdBody& b, const TimeStepInfo& ts, bool started) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "derived" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "particles" << YAML::Value << b.n;
  e << YAML::Key << "bonds_directed" << YAML::Value << b.bonds();
  e << YAML::Key << "horizon" << YAML::Value << num(b.horizon);
  e << YAML::Key << "horizon_in_spacings" << YAML::Value << num(b.horizon / b.spacing);
  e << YAML::Key << "stencil_bonds" << YAML::Value << b.stencil.size();
  e << YAML::Key << "lattice_isotropic_ratio" << YAML::Value << num(b.sums.isotropic_ratio);
  e << YAML::Key << "lattice_uniaxial_ratio" << YAML::Value << num(b.sums.uniaxial_ratio);
  e << YAML::Key << "dt_stable" << YAML::Value << num(ts.stable);
  const bool adapts = time_step_adapts(sc);
  const std::string dt = adapts && !started ? "dt_base" : "dt_initial";
  e << YAML::Key << dt << YAML::Value << num(ts.dt);
  e << YAML::Key << dt + "_rule" << YAML::Value << ts.rule;
  // with grains the step adapts as the run goes (summary.json has what it did)
  if (adapts)
    e << YAML::Key << "dt_adapts" << YAML::Value << true;
  else
    e << YAML::Key << "steps_planned" << YAML::Value << ts.steps;
  emit_pairs(e, b);
  const std::vector<size_t> per = particles_per_material(b);
  e << YAML::Key << "particles_per_material" << YAML::Value << YAML::BeginMap;
  for (int m = 0; m < b.nmat; ++m) e << YAML::Key << sc.materials[m].name << YAML::Value << per[m];
  e << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  if (!opt.resume) prepare_dir(sc, opt);
  Preflight pre = memory_preflight(sc);  // (before the build allocates)
  if (pre.available_bytes > 0 && pre.memory_bytes > pre.available_bytes && !opt.yes)
    throw InputError({sc.source_file}, "target.spacing",
                     fmt::format("the run needs about {:.3g} GB ({} particles, up to {} directed bonds), more than "
                                 "the {:.3g} GB available: use a larger spacing or a smaller target, or --yes to "
                                 "try anyway",
                                 pre.memory_bytes / 1e9, pre.particles, pre.directed_bonds, pre.available_bytes / 1e9));
  Run run(sc, opt);
  run_preflight(sc, run.sim.body(), run.start_step, omp_get_max_threads(), pre,
                run.sim.system().spheres.empty() ? std::numeric_limits<double>::infinity() : run.sim.contact_limit());
  if (!pre.findings.empty() && !opt.resume) {
    std::string what;
    for (const auto& f : pre.findings) what += "\n  " + f;
    if (!opt.yes)
      throw InputError({sc.source_file}, "--yes",
                       "this run is far beyond the usual; pass --yes to run it anyway:" + what);
    fmt::print(stderr, "pdlee: warning: running with --yes:{}\n", what);
  }
  if (!opt.quiet) fmt::print("pdlee: {}\n", describe(pre));
  for (const auto& w : pre.warnings) fmt::print(stderr, "pdlee: warning: {}\n", w);
  const Observers obs = make_observers();
  RowClock clock(sc);
  Checkpointer checkpoints(opt);
  if (opt.resume) {
    resume(run, clock, obs);
  } else {
    remove_checkpoints(run.dir);  // (an earlier run's, which --resume would otherwise take up)
    write_resolved(run);
    for (const auto& o : obs) o->start(run);
    take_row(run, obs);
  }
  write_running_summary(run);
  const double t_end = sc.time.end;
  while (true) {
    take_thread_request(run.dir);
    const auto t0 = Clock::now();
    run.sim.step(t_end);
    run.loop_s += std::chrono::duration<double>(Clock::now() - t0).count();
    run.sampler.step();  // (the peaks of every step, not only of the rows)
    guard_step(run);
    bool settled = false;
    if (sc.time.stop_when_settled) {
      const auto s0 = Clock::now();
      settled = run.settle.step(run.sim, run.sampler);
      run.settle_s += std::chrono::duration<double>(Clock::now() - s0).count();
    }
    const bool at_end = run.sim.system().time >= t_end * (1 - 1e-12);
    run.last_step = at_end || settled;
    if (run.last_step) run.stop_reason = at_end ? "time_end" : "settled";
    const bool stop = g_stop_requested.load() && !run.last_step;  // (a signal at the last step: it completes)
    bool wanted = false;                                          // (every observer sees every step)
    for (const auto& o : obs) wanted = o->after_step(run) || wanted;
    const bool row = clock.due(run.sim) || run.last_step || wanted || run.failed;
    if (row) {
      take_row(run, obs);
      clock.taken(run.sim);
    }
    for (const auto& o : obs) o->step(run);
    // The checkpoint holds the step as a run that goes on has it (a resumed run then goes on as
    // the uninterrupted one); a stop then takes its own row, for the outputs of the stopped run.
    checkpoints.after_step(run, clock, obs, stop);
    if (stop) {
      run.stop = true;
      if (!row) take_row(run, obs);
    }
    if (run.last_step || run.failed || run.stop) break;
  }
  // (every way out of the loop has just taken a row: the summary's last row is the final state; a
  // signal at the last step leaves the run completed)
  run.status = run.failed ? "numerical_failure" : run.stop ? "interrupted" : "completed";
  if (run.status != "completed") run.stop_reason = run.status;
  for (const auto& o : obs) o->finish(run);
  if (run.status == "completed") remove_checkpoints(run.dir);
  const int code = run.status == "completed" ? kExitOk
                   : run.status == "interrupted"
                       ? (g_stop_signal.load() == SIGTERM ? kExitTerminated : kExitInterrupted)
                       : kExitNumerical;
  return {code, run.dir, run.status, run.failure, run.failure_cause};
}

}  // namespace pdlee
