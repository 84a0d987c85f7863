// The console: the opening line (body, grains, time step), the progress bar or lines, and at the
// end the outcome and every file written.
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class Progress {
 public:
  Progress(RunOptions::Progress mode, bool quiet, double t_end, long first_step = 0)
      : t_end_(t_end), first_step_(first_step), start_(Clock::now()), last_(start_) {
    frac0_ = -1;  // (set at the first update: a resumed run's ETA from its own progress)
    if (quiet) mode = RunOptions::Progress::None;
    if (mode == RunOptions::Progress::Auto)
      mode = isatty(STDERR_FILENO) ? RunOptions::Progress::Bar : RunOptions::Progress::Lines;
    mode_ = mode;
  }
  // Progress in simulated time: with spheres the step adapts, so the number of steps is not known.
  void update(long step, double t, bool force = false) {
    if (mode_ == RunOptions::Progress::None) return;
    auto now = Clock::now();
    double since = std::chrono::duration<double>(now - last_).count();
    double el = std::chrono::duration<double>(now - start_).count();
    if (!force && since < (mode_ == RunOptions::Progress::Bar ? 0.2 : 10.0)) return;
    last_ = now;
    double frac = t_end_ > 0 ? std::min(1.0, t / t_end_) : 1.0;
    if (frac0_ < 0) frac0_ = first_step_ > 0 ? frac : 0.0;
    double sps = el > 0 ? (step - first_step_) / el : 0.0;
    double eta = frac > frac0_ ? el * (1 - frac) / (frac - frac0_) : 0.0;
    if (mode_ == RunOptions::Progress::Bar) {
      int w = 30, fill = static_cast<int>(frac * w);
      fmt::print(stderr, "\r[{}{}] {:5.1f}%  t = {:.4g} s  step {}  {:.0f} steps/s  ETA {:.0f} s ",
                 std::string(fill, '#'), std::string(w - fill, '.'), 100 * frac, t, step, sps, eta);
      if (frac >= 1) fmt::print(stderr, "\n");
    } else {
      fmt::print(stderr, "progress: {:5.1f}%  t = {:.4g} s  step {}  {:.0f} steps/s  ETA {:.0f} s\n", 100 * frac, t,
                 step, sps, eta);
    }
    std::fflush(stderr);
  }
  void finish_line() {
    if (mode_ == RunOptions::Progress::Bar) fmt::print(stderr, "\n");
  }

 private:
  RunOptions::Progress mode_;
  double t_end_;
  long first_step_;  // (a resumed run's rate counts its own steps)
  double frac0_;
  Clock::time_point start_, last_;
};

class Console : public Observer {
 public:
  void start(Run& run) override {
    progress_.emplace(run.opt.progress, run.opt.quiet, run.sc.time.end);
    if (run.opt.quiet) return;
    const PdBody& b = run.sim.body();
    const TimeStepInfo& ts = run.start_step;
    const size_t ns = run.sim.system().spheres.size();
    const std::string steps = run.sim.adaptive() ? fmt::format("step adapts (time.adaptive: {})",
                                                               run.sc.time.contact_aware ? "contact_aware" : "paper")
                                                 : counted(ts.steps, "step");
    fmt::print("pdlee: {} particles, {} directed bonds, {} {} dt = {:.4g} s ({}; stable {:.4g} s), {}\n", b.n,
               b.bonds(), ns, ns == 1 ? "sphere," : "spheres,", ts.dt, ts.rule, ts.stable, steps);
  }
  void state(Run& run, StateArchive& a) override {
    if (!a.reading()) return;
    progress_.emplace(run.opt.progress, run.opt.quiet, run.sc.time.end, run.step());
    if (run.opt.quiet) return;
    fmt::print("pdlee: resuming {} at step {}, t = {:.4g} s ({} particles, {} directed bonds)\n", run.sc.name,
               run.step(), run.sim.system().time, run.sim.body().n, run.sim.body().bonds());
    std::fflush(stdout);  // (a log shows where each process began, even one killed later)
  }
  void step(Run& run) override { progress_->update(run.step(), run.sim.system().time, run.last_step); }
  void finish(Run& run) override {
    if (run.status == "interrupted") progress_->finish_line();
    if (run.opt.quiet) return;
    const Sample& s = run.sampler.last_row();
    const std::string how =
        run.stop_reason == "settled"
            ? fmt::format("{} (settled: the impact is over; time.end {:.4g} s)", run.status, run.sc.time.end)
            : run.status;
    fmt::print("pdlee: {} at t = {:.4g} s after {}; {} broken bonds, {} damaged particles, mass removed {:.4g} kg\n",
               how, run.sim.system().time, counted(run.step(), "step"), s.broken_bonds, s.damaged_particles,
               s.mass_removed);
    for (const auto& n : run.notes) fmt::print("pdlee: {}\n", n);
    fmt::print("pdlee: loop {:.2f} s, {:.3g} ns per directed bond-step, {} thread(s)\n", run.loop_s,
               run.ns_per_bond_step(), omp_get_max_threads());
    for (const auto& f : run.files)
      fmt::print("pdlee: {:<9} {}{}\n", f.label, f.path, f.note.empty() ? "" : " " + f.note);
  }

 private:
  std::optional<Progress> progress_;
};

}  // namespace

std::unique_ptr<Observer> make_console_observer() { return std::make_unique<Console>(); }

}  // namespace pdlee
