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
      window_start_((1 - sim.scenario().average_window) * sim.scenario().time.end) {
  sim.track_peaks(sim.scenario().peaks_every_step);
  for (uint32_t i : sim.clamped()) constrained_[i] = 1;
  for (uint32_t i : sim.driven()) constrained_[i] = 1;
  free_ = static_cast<size_t>(std::count(constrained_.begin(), constrained_.end(), 0));
}

void Sampler::step() {
  if (sim_.scenario().peaks_every_step) step_peaks();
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
  if (s.broken_bonds != detached_broken_) {
    detached_ = detached_fragments(sim_.body(), constrained_, MetricMass(sim_));
    detached_broken_ = s.broken_bonds;
  }
  s.detached_mass = detached_.mass;
  s.detached_particles = detached_.particles;
  s.crater_depth = crater_depth(sim_.body(), fields().damage, threshold_);
  return last_;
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
      dir(created_dir(options.output_dir.empty() ? "results/" + scenario.name : options.output_dir)),
      started(Clock::now()),
      sim(scenario),
      start_step(sim.time_step()),
      build_s(seconds_since(started)),
      sampler(sim, scenario.damage_threshold),
      columns(expand_columns(sampler.groups())) {}

double Run::ns_per_bond_step() const {
  const double bond_steps = double(sim.body().bonds()) * double(std::max<long>(1, step()));
  return sim.body().bonds() ? loop_s * 1e9 / bond_steps : 0.0;
}

std::string Run::subdir(const std::string& name) const { return created_dir(dir + "/" + name); }

}  // namespace pdlee
