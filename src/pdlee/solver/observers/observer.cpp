#include "pdlee/solver/observers/observer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pdlee/core/error.hpp"

namespace pdlee {

Sampler::Sampler(Simulation& sim, double damage_threshold)
    : sim_(sim),
      threshold_(damage_threshold),
      groups_(body_groups(sim.body())),
      constrained_(sim.body().n, 0),
      window_start_((1 - sim.scenario().average_window) * sim.scenario().time.end),
      window_of_run_(sim.scenario().time.stop_when_settled) {
  sim.track_peaks(sim.scenario().peaks_every_step);
  for (uint32_t i : sim.clamped()) constrained_[i] = 1;
  for (uint32_t i : sim.driven()) constrained_[i] = 1;
  free_ = static_cast<size_t>(std::count(constrained_.begin(), constrained_.end(), 0));
}

void Sampler::step() {
  if (sim_.scenario().peaks_every_step) step_peaks();
  if (window_of_run_) {
    // each step's value times its length, summed from the start; take_row() reads the window's part
    const double t = sim_.system().time;
    const double prev = run_integral_.empty() ? 0.0 : run_integral_.back();
    run_times_.push_back(t);
    run_integral_.push_back(prev + sim_.time_step().dt * mean_free_displacement(sim_.body(), constrained_, free_));
    return;
  }
  // the time average over the window: each step's value weighted by its length (the part of the
  // step inside the window)
  const double t = sim_.system().time, dt = std::min(sim_.time_step().dt, t - window_start_);
  if (dt > 0) {
    window_integral_ += dt * mean_free_displacement(sim_.body(), constrained_, free_);
    window_time_ += dt;
  }
}

void Sampler::step_peaks() {
  const Simulation::StepPeaks& p = sim_.step_peaks();
  peak_force_ = std::max(peak_force_, p.force);
  peak_contact_force_ = std::max(peak_contact_force_, p.contact_force);
  peak_von_mises_ = std::max(peak_von_mises_, p.von_mises);
}

const Sample& Sampler::take_row() {
  last_ = take_sample(sim_, threshold_, fields(), groups_);
  Sample& s = last_;
  peak_force_ = std::max(peak_force_, s.max_force);
  peak_von_mises_ = std::max(peak_von_mises_, s.max_von_mises);
  peak_contact_force_ = std::max(peak_contact_force_, s.max_contact_force);
  s.peak_force = peak_force_;
  s.peak_von_mises = peak_von_mises_;
  s.peak_contact_force = peak_contact_force_;
  s.mean_displacement_free = mean_free_displacement(sim_.body(), constrained_, free_);
  s.mean_displacement_free_average = window_time_ > 0 ? window_integral_ / window_time_ : 0.0;
  if (window_of_run_ && !run_times_.empty()) {
    // over [(1 - w) T, T], T the time now: the integral at the window's start by the step that
    // holds it (that step's value times its part inside the window, as above)
    const double T = run_times_.back(), t0 = (1 - sim_.scenario().average_window) * T;
    const size_t k =
        static_cast<size_t>(std::upper_bound(run_times_.begin(), run_times_.end(), t0) - run_times_.begin());
    const double before = k == 0 ? 0.0 : run_integral_[k - 1], t_before = k == 0 ? 0.0 : run_times_[k - 1];
    const double value = (run_integral_[k] - before) / (run_times_[k] - t_before);  // the step's (k < size: t0 < T)
    const double at_t0 = before + (t0 - t_before) * value;
    s.mean_displacement_free_average = T > t0 ? (run_integral_.back() - at_t0) / (T - t0) : 0.0;
  }
  if (s.broken_bonds != detached_broken_) {
    count_fragments();
    detached_broken_ = s.broken_bonds;
  }
  s.detached_mass = detached_.mass;
  s.detached_particles = detached_.particles;
  s.crater_depth = crater_depth(sim_.body(), fields().damage, threshold_);
  s.mean_displacement_attached = mean_displacement_of(sim_.body(), attached_);
  s.kinetic_energy_attached = kinetic_energy_of(sim_.body(), attached_);
  s.mean_displacement_free_projected =
      detached_.particles == 0
          ? s.mean_displacement_free
          : projected_free_displacement(sim_.body(), constrained_, free_, fragment_of_,
                                        std::max(0.0, sim_.scenario().time.end - sim_.system().time));
  peak_kinetic_attached_ = std::max(peak_kinetic_attached_, s.kinetic_energy_attached);
  return last_;
}

void Sampler::count_fragments() {
  std::vector<uint8_t> in_body;
  detached_ = detached_fragments(sim_.body(), constrained_, MetricMass(sim_), &in_body, &fragment_of_);
  // the laminate: neither constrained nor detached nor removed (damage above the threshold: a
  // particle left with a bond or two, which can whirl round its partner at constant speed, is
  // debris as the mass removed counts it)
  const std::vector<double>& damage = fields().damage;
  for (size_t i = 0; i < in_body.size(); ++i) in_body[i] = in_body[i] && !constrained_[i] && damage[i] <= threshold_;
  if (in_body != attached_) {
    attached_ = std::move(in_body);
    ++attached_version_;
  }
}

const std::vector<uint8_t>& Sampler::attached() {
  if (attached_.size() != sim_.body().n) count_fragments();  // (no count yet)
  return attached_;
}

const Fields& Sampler::fields() {
  if (fields_step_ != sim_.system().step) {
    compute_fields(sim_, fields_);
    fields_step_ = sim_.system().step;
  }
  return fields_;
}

namespace {

std::string created_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", dir, ec.message()));
  return dir;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

// (members in declaration order: the clock starts before the build, build_s stops after it)
Run::Run(const Scenario& scenario, const RunOptions& options)
    : sc(scenario),
      opt(options),
      dir(created_dir(run_dir(scenario, options))),
      started(Clock::now()),
      sim(scenario),
      start_step(sim.time_step()),
      build_s(seconds_since(started)),
      sampler(sim, scenario.damage_threshold),
      settle(scenario),
      columns(expand_columns(sampler.groups())) {}

double Run::ns_per_bond_step() const {
  const long steps = step() - std::max<long>(resumed_from, 0);  // (this process's)
  const double bond_steps = double(sim.body().bonds()) * double(std::max<long>(1, steps));
  return sim.body().bonds() ? loop_s * 1e9 / bond_steps : 0.0;
}

std::string Run::subdir(const std::string& name) const { return created_dir(dir + "/" + name); }

void Sampler::state(StateArchive& a) {
  a.tag("sampler");
  a(last_, peak_force_, peak_von_mises_, peak_contact_force_, window_integral_, window_time_, run_times_);
  a(run_integral_, detached_broken_, detached_, attached_, fragment_of_, attached_version_, peak_kinetic_attached_);
  if (a.reading()) fields_step_ = -1;  // (the fields of the step are taken again when asked for)
}

}  // namespace pdlee
