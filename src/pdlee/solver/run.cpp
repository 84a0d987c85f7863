#include "pdlee/solver/run.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <omp.h>

#include <csignal>
#include <fstream>

#include "pdlee/core/version.hpp"
#include "pdlee/io/vtu.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};

// SIGINT (Ctrl-C) and SIGTERM (a cluster's time limit, `kill`): finish the step, write every file,
// exit 128 + the signal.
extern "C" void pdlee_on_sigint(int sig) {
  g_stop_signal.store(sig);
  g_stop_requested.store(true);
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

 private:
  long every_;
  double row_time_, next_;
  long last_ = 0;
};

void take_row(Run& run, const Observers& obs) {
  const Sample& s = run.sampler.take_row();
  if (run.sc.time.stop_when_settled) run.settle.row(run.sim, run.sampler);
  if (!std::isfinite(s.energy.total())) run.failed = true;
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

void write_resolved(Run& run) {
  const std::string path = run.dir + "/resolved.yaml";
  write_text_atomic(path, "# Scenario as run by pdlee " + std::string(kVersion) +
                              ": every default filled in, SI units.\n" + run.sc.resolved_yaml + "\n" +
                              derived_yaml(run.sc, run.sim.body(), run.start_step, true));
  run.files.push_back({"resolved", path, "(runs again as is)"});
}

}  // namespace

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
  Run run(sc, opt);
  write_resolved(run);
  const Observers obs = make_observers();
  for (const auto& o : obs) o->start(run);
  take_row(run, obs);
  RowClock clock(sc);
  const double t_end = sc.time.end;
  while (true) {
    take_thread_request(run.dir);
    const auto t0 = Clock::now();
    run.sim.step(t_end);
    run.loop_s += std::chrono::duration<double>(Clock::now() - t0).count();
    run.sampler.step();  // (the peaks of every step, not only of the rows)
    bool settled = false;
    if (sc.time.stop_when_settled) {
      const auto s0 = Clock::now();
      settled = run.settle.step(run.sim, run.sampler);
      run.settle_s += std::chrono::duration<double>(Clock::now() - s0).count();
    }
    const bool at_end = run.sim.system().time >= t_end * (1 - 1e-12);
    run.last_step = at_end || settled;
    if (run.last_step) run.stop_reason = at_end ? "time_end" : "settled";
    run.stop = g_stop_requested.load();
    bool wanted = false;  // (every observer sees every step)
    for (const auto& o : obs) wanted = o->after_step(run) || wanted;
    if (clock.due(run.sim) || run.last_step || run.stop || wanted) {
      take_row(run, obs);
      clock.taken(run.sim);
    }
    for (const auto& o : obs) o->step(run);
    if (run.last_step || run.failed || run.stop) break;
  }
  // (every way out of the loop has just taken a row: the summary's last row is the final state)
  run.status = run.failed ? "numerical_failure" : run.stop ? "interrupted" : "completed";
  if (run.status != "completed") run.stop_reason = run.status;
  for (const auto& o : obs) o->finish(run);
  const int code = run.status == "completed" ? kExitOk
                   : run.status == "interrupted"
                       ? (g_stop_signal.load() == SIGTERM ? kExitTerminated : kExitInterrupted)
                       : kExitNumerical;
  return {code, run.dir, run.status};
}

}  // namespace pdlee
