#include "pdlee/solver/observers/observer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "pdlee/core/error.hpp"

namespace pdlee {

Sampler::Sampler(const Simulation& sim, double damage_threshold)
    : sim_(sim), threshold_(damage_threshold), groups_(body_groups(sim.body())) {}

const Fields& Sampler::fields() {
  if (fields_step_ != sim_.system().step) {
    compute_fields(sim_, fields_);
    fields_step_ = sim_.system().step;
  }
  return fields_;
}

const Sample& Sampler::take_row() {
  last_ = take_sample(sim_, threshold_, fields(), groups_);
  return last_;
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
