#pragma once
// time.stop_when: settled: the run ends before time.end once the impact is over (docs/model.md,
// "Stopping when settled"). The watch looks every window / 20 of simulated time (at the first step
// at or after each check time); the run has settled at the first check at which all hold:
//  1. every grain is clear of the attached body (Sampler::attached: neither clamped, driven, in a
//     detached fragment nor removed): its surface gap to the nearest attached particle, |x_s - x_i| - R_s -
//     dx/2, is at least time.settle.clearance spacings and not closing, (x_s - x_i) . (v_s - v_i)
//     >= 0; it touches no wall and no other grain and is not closing on a wall. It may touch
//     detached fragments (debris does not load the laminate). A grain on a straight line away
//     from a convex body does not come back;
//  2. no indenter touches the body;
//  3. the laminate is quiet: its bonds broken in the last time.settle.window are at most
//     time.settle.break_fraction of all broken so far (with 0: none broke). The bonds broken since
//     the last check count, all of them (directed, as broken_bonds), when a grain was not clear at
//     this check or the last; otherwise those with an end in the attached body, each once per end
//     there (a bond within the body twice, as broken_bonds; one to a fragment once). Bonds between
//     particles of detached fragments (debris breaking up in flight) do not count. They are booked
//     at the check's time. Damage, the removed particles and the laminate's fragments change only
//     when its bonds break. No run settles before one window;
//  4. the attached particles' kinetic energy is at most time.settle.kinetic_fraction of its
//     largest value at the time-series rows so far.
// Cost per check: 1 is a pass over the particles per grain; 3, where bonds broke while the grains
// are clear, a pass over the bond codes of the attached body's rows; 4, once 1-3 hold, a pass over
// the particles. The attached set is the one the sampler counted last (at a time-series row where
// bonds broke): a fragment not yet counted is taken as attached, which can only hold the stop back.
// When a row's count changes the set, the breaks since the last check are booked by the set before.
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
  static constexpr int kChecksPerWindow = 20;
  explicit SettleWatch(const Scenario& sc);
  // After every step (and the sampler's step): whether the run has settled (then at every later
  // call too; the settled time is the first one's).
  bool step(const Simulation& sim, Sampler& sampler);
  // After every time-series row (the sampler may have counted the fragments anew).
  void row(const Simulation& sim, Sampler& sampler);
  [[nodiscard]] bool settled() const { return settled_; }
  [[nodiscard]] double settled_time() const { return settled_time_; }  // NaN: not settled
  // The check that last booked breaks that count (3); NaN: none yet
  [[nodiscard]] double last_break_time() const { return last_break_; }
  // summary.json's `settle`: the criterion's values and what the run did.
  [[nodiscard]] nlohmann::ordered_json summary() const;
  void state(class StateArchive& a);  // (checkpoints)

 private:
  [[nodiscard]] bool grains_clear(const Simulation& sim, const std::vector<uint8_t>& attached) const;
  [[nodiscard]] uint64_t counted_in_window(double t) const;  // the breaks booked in (t - window, t]
  // books the breaks since the last check at t (clear: whether the grains are clear now)
  void attribute(const Simulation& sim, double t, bool clear);
  void take_set(const Simulation& sim, Sampler& sampler);  // the sampler's attached set, and a base for it
  double window_, fraction_, break_fraction_, clearance_;  // clearance in metres
  double check_every_, next_check_ = 0;
  uint64_t broken_ = 0, pending_ = 0;  // Simulation::broken_this_run at the last step; broken since the last check
  // the attached set the laminate's breaks are told by, its version, and the broken directed
  // bonds in its rows (broken_bonds_of) when last looked at (valid: no break booked without it since)
  std::vector<uint8_t> set_;
  uint64_t set_version_ = UINT64_MAX, base_ = 0;
  bool base_valid_ = false;
  double last_break_ = std::numeric_limits<double>::quiet_NaN();
  // the breaks that count (3), booked at the checks: the count so far, and after each booking its
  // time and the count
  uint64_t counted_ = 0, in_window_at_settle_ = 0;
  std::vector<std::pair<double, uint64_t>> history_;
  bool settled_ = false, was_clear_ = false;  // was_clear_: 1 held at the last check
  double settled_time_ = std::numeric_limits<double>::quiet_NaN();
  double kinetic_at_settle_ = 0, peak_at_settle_ = 0;
  long debris_checks_ = 0;  // checks whose breaks were all in detached fragments
};

}  // namespace pdlee
