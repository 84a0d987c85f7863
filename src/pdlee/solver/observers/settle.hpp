#pragma once
// time.stop_when: settled: the run ends before time.end once the impact is over (docs/model.md,
// "Stopping when settled"). It has settled at the end of the first step at which all hold:
//  1. every grain is clear of the attached body (Sampler::attached: neither clamped, driven nor in
//     a detached fragment): its surface gap to the nearest attached particle, |x_s - x_i| - R_s -
//     dx/2, is at least time.settle.clearance spacings and not closing, (x_s - x_i) . (v_s - v_i)
//     >= 0; it touches no wall and no other grain and is not closing on a wall. It may touch
//     detached fragments (debris does not load the laminate). A grain on a straight line away
//     from a convex body does not come back;
//  2. no indenter touches the body;
//  3. the laminate is quiet: the bonds broken in the last time.settle.window that count are at
//     most time.settle.break_fraction of all broken so far (with 0: none broke). The bonds broken
//     at a step count (all of them, directed, as broken_bonds) while a grain is not clear (1), at
//     the step they clear, and where one of them has an end in the attached body; a step that
//     broke bonds only between particles of detached fragments (debris breaking up in flight)
//     does not count. Damage, the removed particles and the fragments of the laminate change only
//     when its bonds break. No run settles before one window;
//  4. the attached particles' kinetic energy is at most time.settle.kinetic_fraction of its
//     largest value at the time-series rows so far.
// Checked after every step: 1 is a pass over the particles per grain; at a step that broke bonds
// while the grains were clear, 3 counts the broken bonds in the attached body's rows (a pass over
// the bond codes) and, when the laminate's count went up, the fragments again (union-find); 4
// is a pass over the particles once 1-3 hold. The attached set is the one last counted (at a
// time-series row where bonds broke, or by 3): a fragment not yet counted is taken as attached,
// which can only hold the stop back.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "pdlee/solver/simulation.hpp"

namespace pdlee {

class Sampler;

// A grain's surface gap to the nearest particle with in[i] != 0 (the lowest index of equally
// near ones; infinite without any), |x_s - x_i| - R_s - dx/2, and the rate at which that gap
// closes, (x_i - x_s) . (v_s - v_i) / |x_s - x_i| (> 0: approaching).
struct GrainClearance {
  double gap = std::numeric_limits<double>::infinity();
  double closing = 0;
  uint32_t nearest = UINT32_MAX;
};
GrainClearance grain_clearance(const Simulation& sim, size_t grain, const std::vector<uint8_t>& in);

class SettleWatch {
 public:
  explicit SettleWatch(const Scenario& sc);
  // After every step (and the sampler's step): whether the run has settled (then at every later
  // call too; the settled time is the first one's).
  bool step(const Simulation& sim, Sampler& sampler);
  // After every time-series row (the sampler may have counted the fragments anew).
  void row(const Simulation& sim, Sampler& sampler);
  [[nodiscard]] bool settled() const { return settled_; }
  [[nodiscard]] double settled_time() const { return settled_time_; }  // NaN: not settled
  // The end of the last step that broke a bond that counts (3); NaN: none yet
  [[nodiscard]] double last_break_time() const { return last_break_; }
  // summary.json's `settle`: the criterion's values and what the run did.
  [[nodiscard]] nlohmann::ordered_json summary() const;

 private:
  [[nodiscard]] bool grains_clear(const Simulation& sim, const std::vector<uint8_t>& attached) const;
  void rebase(const Simulation& sim, Sampler& sampler);
  [[nodiscard]] uint64_t counted_in_window(double t) const;  // the breaks that count in (t - window, t]
  double window_, fraction_, break_fraction_, clearance_;    // clearance in metres
  uint64_t broken_ = 0;                                      // Simulation::broken_this_run at the last step
  // the broken directed bonds in the attached body's rows (broken_bonds_of) for the attached set
  // of version base_version_
  uint64_t base_ = 0, base_version_ = UINT64_MAX;
  double last_break_ = std::numeric_limits<double>::quiet_NaN();
  // the breaks that count (3), directed: all of a step that counts; after each such step, its time
  // and the count so far
  uint64_t counted_ = 0, in_window_at_settle_ = 0;
  std::vector<std::pair<double, uint64_t>> history_;
  bool settled_ = false, was_clear_ = false;  // was_clear_: 1 held at the last step
  double settled_time_ = std::numeric_limits<double>::quiet_NaN();
  double kinetic_at_settle_ = 0, peak_at_settle_ = 0;
  long debris_steps_ = 0;  // steps whose breaks were all in detached fragments
};

}  // namespace pdlee
