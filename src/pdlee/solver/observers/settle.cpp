#include "pdlee/solver/observers/settle.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iterator>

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
      clearance_(sc.time.settle_clearance * sc.target.spacing) {}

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

void SettleWatch::rebase(const Simulation& sim, Sampler& sampler) {
  base_ = broken_bonds_of(sim.body(), sampler.attached());
  base_version_ = sampler.attached_version();
}

void SettleWatch::row(const Simulation& sim, Sampler& sampler) {
  // the state is the row's: no break since the sampler's count, so the base holds for its set
  if (!settled_ && sampler.attached_version() != base_version_) rebase(sim, sampler);
}

bool SettleWatch::step(const Simulation& sim, Sampler& sampler) {
  if (settled_) return true;
  const double t = sim.system().time;
  const bool broke = sim.broken_this_run() != broken_;
  const uint64_t broken_before = broken_;
  broken_ = sim.broken_this_run();
  bool clear = grains_clear(sim, sampler.attached());
  bool count_again = clear && !was_clear_;  // (the grains have just cleared: a base for the debris to come)
  if (broke) {
    // 3: while a grain is not clear every break counts (the impact is on), and at the step they
    // clear; after, the laminate's: its rows' broken bonds against the base (a base for another
    // attached set than the current one is no base: then the break counts too)
    const bool counts = !clear || !was_clear_ || base_version_ != sampler.attached_version() ||
                        broken_bonds_of(sim.body(), sampler.attached()) != base_;
    if (counts) {
      last_break_ = t;
      counted_ += broken_ - broken_before;
      history_.emplace_back(t, counted_);
    } else {
      ++debris_steps_;
    }
    count_again = count_again || (counts && clear);
  }
  if (count_again) {
    sampler.recount_attached();  // (the new fragments leave the set: their breaking up no longer counts)
    rebase(sim, sampler);
    clear = grains_clear(sim, sampler.attached());
  }
  was_clear_ = clear;
  if (!clear) return false;
  for (const Vec3& f : sim.indenter_forces())  // 2
    if (f.x != 0 || f.y != 0 || f.z != 0) return false;
  // 3: quiet for the window: the breaks that count since t - window at most break_fraction of all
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
  j["debris_break_steps"] = debris_steps_;
  j["counted_broken_bonds"] = counted_;
  if (settled_) {
    j["broken_bonds_in_window"] = in_window_at_settle_;
    j["kinetic_energy_attached"] = kinetic_at_settle_;
    j["peak_kinetic_energy_attached"] = peak_at_settle_;
  }
  return j;
}

}  // namespace pdlee
