#include "pdlee/solver/observers/settle.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "pdlee/core/archive.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

GrainClearance grain_clearance(const Simulation& sim, size_t grain, const std::vector<uint8_t>& in) {
  const PdBody& b = sim.body();
  const Sphere& s = sim.system().spheres[grain];
  // the nearest by centre distance (all particles have the radius dx/2), per thread, then the
  // smallest (r^2, index): the same particle for any number of threads
  double best = std::numeric_limits<double>::infinity();
  uint32_t nearest = UINT32_MAX;
#pragma omp parallel
  {
    double mine = std::numeric_limits<double>::infinity();
    uint32_t at = UINT32_MAX;
#pragma omp for schedule(static) nowait
    for (size_t i = 0; i < b.n; ++i) {
      if (!in[i]) continue;
      const Vec3 d = s.x - b.position(i);
      const double r2 = dot(d, d);
      if (r2 < mine) {
        mine = r2;
        at = static_cast<uint32_t>(i);
      }
    }
#pragma omp critical
    if (mine < best || (mine == best && at < nearest)) {
      best = mine;
      nearest = at;
    }
  }
  GrainClearance c;
  if (nearest == UINT32_MAX) return c;
  c.nearest = nearest;
  const Vec3 d = s.x - b.position(nearest);
  const double r = std::sqrt(best);
  c.gap = r - s.radius - 0.5 * b.spacing;
  const Vec3 vi{b.v[0][nearest], b.v[1][nearest], b.v[2][nearest]};
  c.closing = r > 0 ? -dot(d, s.v - vi) / r : 0.0;
  return c;
}

SettleWatch::SettleWatch(const Scenario& sc)
    : window_(sc.time.settle_window),
      fraction_(sc.time.settle_kinetic_fraction),
      break_fraction_(sc.time.settle_break_fraction),
      clearance_(sc.time.settle_clearance * sc.target.spacing),
      check_every_(sc.time.settle_window / kChecksPerWindow) {}

bool SettleWatch::grains_clear(const Simulation& sim, const std::vector<uint8_t>& attached) const {
  const auto& spheres = sim.system().spheres;
  const auto& states = sim.sphere_contact().sphere_states();
  for (size_t k = 0; k < spheres.size(); ++k) {
    if (states[k].other_contacts > 0) return false;  // a wall or another grain
    const Sphere& s = spheres[k];
    for (const auto& w : sim.scenario().walls)
      if (dot(s.x - w.point, w.normal) - s.radius < clearance_ || dot(s.v, w.normal) < 0) return false;
    const GrainClearance c = grain_clearance(sim, k, attached);
    if (c.gap < clearance_ || c.closing > 0) return false;
  }
  return true;
}

void SettleWatch::attribute(const Simulation& sim, double t, bool clear) {
  if (pending_ == 0) return;
  // 3: while (or just after) a grain was not clear every break counts; after, the laminate's:
  // the broken bonds in the rows of the set the base was taken for, against the base
  uint64_t laminate = pending_;
  if (clear && was_clear_ && base_valid_) {
    const uint64_t now = broken_bonds_of(sim.body(), set_);
    laminate = now - base_;
    base_ = now;
  } else {
    base_valid_ = false;  // (the breaks moved the rows' count: a new base at the next row)
  }
  pending_ = 0;
  if (laminate == 0) {
    ++debris_checks_;
    return;
  }
  counted_ += laminate;
  history_.emplace_back(t, counted_);
  last_break_ = t;
}

void SettleWatch::take_set(const Simulation& sim, Sampler& sampler) {
  set_ = sampler.attached();
  set_version_ = sampler.attached_version();
  base_ = broken_bonds_of(sim.body(), set_);
  base_valid_ = true;
}

void SettleWatch::row(const Simulation& sim, Sampler& sampler) {
  if (settled_) return;
  // a row's count of the fragments changed the attached set: the breaks since the last check go
  // by the set before, then the new one is taken (and a base for it, the rows' state)
  if (sampler.attached_version() != set_version_ || !base_valid_) {
    attribute(sim, sim.system().time, was_clear_);
    take_set(sim, sampler);
  }
}

bool SettleWatch::step(const Simulation& sim, Sampler& sampler) {
  if (settled_) return true;
  const double t = sim.system().time;
  pending_ += sim.broken_this_run() - broken_;
  broken_ = sim.broken_this_run();
  if (t < next_check_ * (1 - 1e-12)) return false;
  next_check_ = t + check_every_;
  if (set_version_ == UINT64_MAX) take_set(sim, sampler);    // (no row yet)
  const bool clear = grains_clear(sim, sampler.attached());  // 1
  attribute(sim, t, clear);
  was_clear_ = clear;
  if (!clear) return false;
  for (const Vec3& f : sim.indenter_forces())  // 2
    if (f.x != 0 || f.y != 0 || f.z != 0) return false;
  // 3: quiet for the window: the laminate's breaks since t - window at most break_fraction of all
  // broken so far (none with 0); no run settles before one window
  if (t < window_ * (1 - 1e-12)) return false;
  if (counted_in_window(t) > break_fraction_ * static_cast<double>(broken_)) return false;
  // 4: the attached body's kinetic energy against its peak at the rows
  const double ke = kinetic_energy_of(sim.body(), sampler.attached());
  const double peak = std::max(sampler.peak_kinetic_energy_attached(), ke);
  if (ke > fraction_ * peak) return false;
  settled_ = true;
  settled_time_ = t;
  in_window_at_settle_ = counted_in_window(t);
  kinetic_at_settle_ = ke;
  peak_at_settle_ = peak;
  return true;
}

uint64_t SettleWatch::counted_in_window(double t) const {
  // the count at the last counted step at or before t - window (0 before the first)
  const double from = t - window_ * (1 - 1e-12);
  const auto after = std::upper_bound(history_.begin(), history_.end(), from,
                                      [](double x, const std::pair<double, uint64_t>& h) { return x < h.first; });
  return counted_ - (after == history_.begin() ? 0 : std::prev(after)->second);
}

nlohmann::ordered_json SettleWatch::summary() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  nlohmann::ordered_json j;
  j["window"] = window_;
  j["break_fraction"] = break_fraction_;
  j["kinetic_fraction"] = fraction_;
  j["clearance"] = clearance_;
  j["settled_time"] = num(settled_time_);
  j["last_bond_break_time"] = num(last_break_);
  j["check_interval"] = check_every_;
  j["debris_break_checks"] = debris_checks_;
  j["counted_broken_bonds"] = counted_;
  if (settled_) {
    j["broken_bonds_in_window"] = in_window_at_settle_;
    j["kinetic_energy_attached"] = kinetic_at_settle_;
    j["peak_kinetic_energy_attached"] = peak_at_settle_;
  }
  return j;
}

void SettleWatch::state(StateArchive& a) {
  a.tag("settle");
  a(next_check_, broken_, pending_, set_, set_version_, base_, base_valid_, last_break_, counted_);
  a(in_window_at_settle_, history_, settled_, was_clear_, settled_time_, kinetic_at_settle_, peak_at_settle_);
  a(debris_checks_);
}

}  // namespace pdlee
