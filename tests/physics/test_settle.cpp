// time.stop_when: settled (solver/observers/settle.hpp) against the criterion evaluated by brute
// force at every step, and the attached particles' mean displacement (mean_displacement_attached)
// against hand-made states.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "helpers.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/solver/observers/observer.hpp"
#include "pdlee/solver/observers/settle.hpp"

using namespace pdlee;

namespace {

constexpr double kDx = 0.5e-3;

// A 2 mm sand grain at `speed` straight down onto an 8 x 8 x 3 mm gelcoat block from `gap` above
// its particles, the block's bottom clamped and its sides absorbing (the waves die out), with the
// settle stop.
std::string grain_on_block(const std::string& speed, const std::string& settle, double gap_mm = 0.05) {
  std::string materials = test::kLaminateMaterials;
  materials.replace(materials.find("materials:\n"), 11,
                    "materials:\n  sand: {density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}\n");
  return fmt::format(R"({}
target:
  shape: {{type: box, min: [-4 mm, -4 mm, -3 mm], max: [4 mm, 4 mm, 0]}}
  spacing: 0.5 mm
  material: gelcoat
  boundary:
    - {{type: clamped, region: {{type: box, min: [-1, -1, -1], max: [1, 1, -2.5 mm]}}}}
    - {{type: absorbing, point: [-4 mm, 0, 0], normal: [1, 0, 0], thickness: 2 mm}}
    - {{type: absorbing, point: [4 mm, 0, 0], normal: [-1, 0, 0], thickness: 2 mm}}
    - {{type: absorbing, point: [0, -4 mm, 0], normal: [0, 1, 0], thickness: 2 mm}}
    - {{type: absorbing, point: [0, 4 mm, 0], normal: [0, -1, 0], thickness: 2 mm}}
    - {{type: absorbing, point: [0, 0, -3 mm], normal: [0, 0, 1], thickness: 3 mm}}
impactors:
  - {{material: sand, diameter: 2 mm, position: [0.1 mm, 0.2 mm, {} mm], velocity: [0, 0, {}]}}
contact: {{restitution: 0.5, friction: 0.3}}
time: {{end: 200 us, max_step: 3e-8 s, adaptive: contact_aware, stop_when: settled, settle: {{{}}}}}
)",
                     materials, 1 + gap_mm, speed, settle);
}

// The criterion of settle.hpp, by brute force from the state after each step: the fragments
// counted afresh at every step (the tests take a row at every step, so the sampler's attached set
// is the last step's), the newly broken bonds found against a copy of the last step's codes.
// Checks every window / 20 as the watch; the breaks since the last check are booked at a check,
// and at a step whose fragments changed the attached set (by the set before).
class Reference {
 public:
  explicit Reference(const Simulation& sim)
      : sc_(sim.scenario()),
        constrained_(sim.body().n, 0),
        every_(sim.scenario().time.settle_window / SettleWatch::kChecksPerWindow) {
    for (uint32_t i : sim.clamped()) constrained_[i] = 1;
    for (uint32_t i : sim.driven()) constrained_[i] = 1;
    codes_ = sim.body().bond_code;
    attached_ = attached(sim);
    peak_ = kinetic(sim, attached_);
  }
  struct Conditions {
    bool checked = false, grains_clear = false, quiet = false, calm = false;
    double energy_ratio = 0;
    uint64_t in_window = 0;  // the breaks that count in the window
    [[nodiscard]] bool all() const { return checked && grains_clear && quiet && calm; }
  };
  Conditions after_step(const Simulation& sim) {
    const PdBody& b = sim.body();
    const double t = sim.system().time;
    total_ = 0;
    for (size_t i = 0; i < b.n; ++i)
      for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
        if (!(b.bond_code[k] & kBondBroken)) continue;
        ++total_;
        if (!(codes_[k] & kBondBroken)) pending_.push_back(static_cast<uint32_t>(i));  // (the row it breaks in)
      }
    codes_ = b.bond_code;
    Conditions c;
    if (t >= next_ * (1 - 1e-12)) {
      next_ = t + every_;
      c.checked = true;
      c.grains_clear = grains_clear(sim, attached_);
      book(t, c.grains_clear && was_clear_);
      was_clear_ = c.grains_clear;
      uint64_t in_window = 0;
      for (const auto& [tk, n] : booked_)
        if (tk > t - sc_.time.settle_window * (1 - 1e-12)) in_window += n;
      c.in_window = in_window;
      c.quiet = t >= sc_.time.settle_window * (1 - 1e-12) &&
                double(in_window) <= sc_.time.settle_break_fraction * double(total_);
      const double ke = kinetic(sim, attached_), peak = std::max(peak_, ke);
      c.calm = ke <= sc_.time.settle_kinetic_fraction * peak;
      c.energy_ratio = peak > 0 ? ke / peak : 0.0;
    }
    // the row: the fragments counted again; a changed set books what broke since the check first
    const std::vector<uint8_t> now = attached(sim);
    if (now != attached_) book(t, was_clear_);
    attached_ = now;
    peak_ = std::max(peak_, kinetic(sim, now));
    return c;
  }
  long debris_checks = 0;
  [[nodiscard]] double last_break() const { return last_break_; }

 private:
  // the pending breaks: all of them, or (laminate) those in the rows of the attached set
  void book(double t, bool laminate) {
    if (pending_.empty()) return;
    uint64_t n = 0;
    for (uint32_t i : pending_) n += !laminate || attached_[i];
    pending_.clear();
    if (n == 0) {
      ++debris_checks;
      return;
    }
    booked_.emplace_back(t, n);
    last_break_ = t;
  }
  std::vector<uint8_t> attached(const Simulation& sim) const {
    std::vector<uint8_t> in;
    detached_fragments(sim.body(), constrained_, MetricMass(sim), &in);
    Fields f;
    compute_fields(sim, f);
    for (size_t i = 0; i < in.size(); ++i) in[i] = in[i] && !constrained_[i] && f.damage[i] <= sc_.damage_threshold;
    return in;
  }
  static double kinetic(const Simulation& sim, const std::vector<uint8_t>& in) {
    const PdBody& b = sim.body();
    double e = 0;
    for (size_t i = 0; i < b.n; ++i)
      if (in[i]) e += 0.5 * b.mass[i] * (b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]);
    return e;
  }
  bool grains_clear(const Simulation& sim, const std::vector<uint8_t>& in) const {
    const PdBody& b = sim.body();
    for (size_t k = 0; k < sim.system().spheres.size(); ++k) {
      const Sphere& s = sim.system().spheres[k];
      if (sim.sphere_contact().sphere_states()[k].other_contacts > 0) return false;
      double best = std::numeric_limits<double>::infinity();
      size_t at = 0;
      for (size_t i = 0; i < b.n; ++i)
        if (in[i] && norm(s.x - b.position(i)) < best) best = norm(s.x - b.position(i)), at = i;
      if (best - s.radius - 0.5 * b.spacing < sc_.time.settle_clearance * b.spacing) return false;
      if (dot(s.x - b.position(at), s.v - Vec3{b.v[0][at], b.v[1][at], b.v[2][at]}) < 0) return false;
    }
    return true;
  }
  const Scenario& sc_;
  std::vector<uint8_t> constrained_, attached_;
  std::vector<uint16_t> codes_;
  std::vector<uint32_t> pending_;                    // the rows of the bonds broken since the last booking
  std::vector<std::pair<double, uint64_t>> booked_;  // per booking that counts: its time, its breaks
  uint64_t total_ = 0;                               // broken directed bonds
  double every_, next_ = 0, peak_ = 0, last_break_ = std::numeric_limits<double>::quiet_NaN();
  bool was_clear_ = false;
};

// Runs the scenario as run_scenario does, a row at every step (the sampler's fragments then are
// the reference's), up to `upto` steps past the settle stop; per step the reference's conditions.
struct Trace {
  std::vector<double> time;
  std::vector<Reference::Conditions> ref;
  std::vector<bool> settled;           // the watch's answer
  std::vector<bool> contact;           // a grain touches a particle
  std::vector<double> ref_last_break;  // the reference's last break that counts, after each step
  double last_contact = -1, last_break = std::numeric_limits<double>::quiet_NaN();
  long debris_checks = 0;
  SettleWatch* watch = nullptr;
};

Trace run_watched(const Scenario& sc, const std::function<void(Simulation&)>& edit = {}, long upto = 3) {
  Simulation sim(sc);
  if (edit) edit(sim);
  Sampler sampler(sim, sc.damage_threshold);
  static thread_local std::unique_ptr<SettleWatch> watch;
  watch = std::make_unique<SettleWatch>(sc);
  Reference ref(sim);
  sampler.take_row();
  watch->row(sim, sampler);
  Trace tr;
  tr.watch = watch.get();
  long after = -1;
  while (sim.system().time < sc.time.end && after < upto) {
    sim.step(sc.time.end);
    sampler.step();
    tr.settled.push_back(watch->step(sim, sampler));
    sampler.take_row();
    watch->row(sim, sampler);
    tr.time.push_back(sim.system().time);
    tr.ref.push_back(ref.after_step(sim));
    tr.ref_last_break.push_back(ref.last_break());
    tr.contact.push_back(!sim.system().spheres.empty() && sim.sphere_contact().active() > 0);
    if (tr.contact.back()) tr.last_contact = sim.system().time;
    if (after >= 0 || tr.settled.back()) ++after;
  }
  tr.last_break = ref.last_break();
  tr.debris_checks = ref.debris_checks;
  return tr;
}

// The first step at which the reference's conditions all hold, and the watch's first settled step.
std::pair<long, long> first_settled(const Trace& tr) {
  long ref = -1, got = -1;
  for (size_t k = 0; k < tr.time.size(); ++k) {
    if (ref < 0 && tr.ref[k].all()) ref = static_cast<long>(k);
    if (got < 0 && tr.settled[k]) got = static_cast<long>(k);
  }
  return {ref, got};
}

// The check before step k's.
size_t previous_check(const Trace& tr, long k) {
  for (long j = k - 1; j >= 0; --j)
    if (tr.ref[j].checked) return static_cast<size_t>(j);
  ADD_FAILURE() << "no check before step " << k;
  return 0;
}

}  // namespace

TEST(Settle, TheStopIsTheFirstCheckAtWhichTheCriterionHolds) {
  // 70 m/s: the grain breaks bonds, rebounds and the block rings down. The stop is the reference's
  // first step with every condition, and each of the bonds and the energy held it back at some
  // step before. With break_fraction 0.05 and the energy not checked it comes sooner, with bonds
  // breaking in its window (a few against all broken) and after it.
  double strict_last_break = 0;
  for (const std::string fraction : {"0", "0.05"}) {
    const Scenario sc =
        test::scenario(grain_on_block("-70 m/s", "window: 3 us, break_fraction: " + fraction +
                                                     ", kinetic_fraction: " + (fraction == "0" ? "0.0015" : "1")));
    const Trace tr = run_watched(sc);
    const auto [ref, got] = first_settled(tr);
    ASSERT_GE(ref, 0) << "the reference settles within the run";
    EXPECT_EQ(got, ref) << "watch at t = " << (got >= 0 ? tr.time[got] : -1) << " s, reference at " << tr.time[ref];
    EXPECT_NEAR(tr.watch->settled_time(), tr.time[ref], 1e-15);
    EXPECT_NEAR(tr.watch->last_break_time(), tr.ref_last_break[ref], 1e-15);
    bool held_by_breaks = false, held_by_energy = false;
    for (long k = 0; k < ref; ++k) {
      const auto& c = tr.ref[k];
      held_by_breaks = held_by_breaks || (c.checked && c.grains_clear && !c.quiet);
      held_by_energy = held_by_energy || (c.checked && c.grains_clear && c.quiet && !c.calm);
    }
    std::printf(
        "break_fraction %s: settled at %.4g us (last break %.4g us, last contact %.4g us, %lu breaks in "
        "the window, %ld checks of debris breaks)\n",
        fraction.c_str(), tr.time[ref] * 1e6, tr.last_break * 1e6, tr.last_contact * 1e6,
        static_cast<unsigned long>(tr.ref[ref].in_window), tr.debris_checks);
    EXPECT_GT(tr.time[ref], tr.last_contact) << "not while the grain touches the body";
    if (fraction == "0") {
      strict_last_break = tr.last_break;
      EXPECT_TRUE(held_by_breaks) << "bonds broke after the grain was clear";
      EXPECT_TRUE(held_by_energy) << "the body still moved when all else held";
      EXPECT_GE(tr.time[ref] - tr.last_break, sc.time.settle_window * (1 - 1e-12));
    } else {
      EXPECT_GT(tr.ref[ref].in_window, 0u) << "stopped with breaks in the window";
      EXPECT_LT(tr.time[ref], strict_last_break) << "and before the last";
    }
  }
}

TEST(Settle, ABodyStillBreakingKeepsTheRunGoing) {
  // No grain: the top 2 mm of a block pulled up at 30 m/s from its clamped bottom breaks bonds
  // for longer than the 0.12 us window (from about 0.1 us to 0.31 us); the run settles one window
  // after the last break, at the reference's step.
  auto box = [](const std::string& fraction) {
    return test::box_yaml(6, 6, 6, 1e-3, "gelcoat",
                          "  boundary: [{type: velocity, velocity: [0, 0, 30 m/s], region: {type: box, min: [-1, -1, "
                          "4 mm], max: [1, 1, 1]}},\n"
                          "             {type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]",
                          "time: {end: 20 us, stop_when: settled, settle: {window: 0.12 us, kinetic_fraction: 1, "
                          "break_fraction: " +
                              fraction + "}}",
                          "1.5001 dx");
  };
  const Scenario strict = test::scenario(box("0"));
  const Trace tr = run_watched(strict);
  const auto [ref, got] = first_settled(tr);
  ASSERT_GE(ref, 0);
  EXPECT_EQ(got, ref);
  const double w = strict.time.settle_window;
  EXPECT_GT(tr.last_break, 2 * w) << "bonds broke for longer than a window (else this test shows nothing)";
  EXPECT_GE(tr.time[ref] - tr.last_break, w * (1 - 1e-12)) << "a window after the last break";
  EXPECT_FALSE(tr.ref[previous_check(tr, ref)].quiet) << "and not later";
  for (long k = 0; k < ref; ++k) EXPECT_FALSE(tr.settled[k]) << "step " << k;
}

TEST(Settle, DebrisBreakingUpDoesNotHoldTheStop) {
  // The top layer of a clamped 6 x 6 x 4 mm block, cut free by hand, flies up and tears in two
  // (its halves at -+20 m/s along x): its bonds break, the body's do not, and the run settles
  // once a window has passed (the start counts as a break), as if nothing broke. Left bonded to
  // the block, the same layer tears the laminate itself and holds the stop back.
  const std::string yaml = test::box_yaml(
      6, 6, 4, 1e-3, "gelcoat",
      "  boundary: [{type: clamped, region: {type: box, min: [-1, -1, -1], max: [1, 1, 1 mm]}}]",
      "time: {end: 4 us, stop_when: settled, settle: {window: 0.2 us, kinetic_fraction: 1, break_fraction: 0}}",
      "1.5001 dx");
  const Scenario sc = test::scenario(yaml);
  auto tear = [](bool cut) {
    return [cut](Simulation& sim) {
      PdBody& b = sim.body();
      auto top = [&](size_t i) { return b.X[2][i] > 3e-3; };
      if (cut) test::break_bonds(b, [&](size_t i, size_t j) { return top(i) != top(j); });
      for (size_t i = 0; i < b.n; ++i)
        if (top(i)) {
          b.v[0][i] = b.X[0][i] > 3e-3 ? 20 : -20;
          b.v[2][i] = cut ? 10 : 0;
        }
      sim.refresh_forces();
    };
  };
  const Trace debris = run_watched(sc, tear(true));
  const auto [ref, got] = first_settled(debris);
  ASSERT_GE(ref, 0);
  EXPECT_EQ(got, ref);
  EXPECT_GT(debris.debris_checks, 0) << "the cut layer broke bonds (else this test shows nothing)";
  EXPECT_TRUE(std::isnan(debris.last_break)) << "none of them counted";
  EXPECT_GE(debris.time[ref], sc.time.settle_window * (1 - 1e-12));
  EXPECT_LT(debris.time[previous_check(debris, ref)], sc.time.settle_window)
      << "settled at the first check of a full window";

  const Trace laminate = run_watched(sc, tear(false));
  const auto [lref, lgot] = first_settled(laminate);
  EXPECT_EQ(lgot, lref);
  EXPECT_GT(laminate.last_break, sc.time.settle_window) << "the bonded layer tears the block";
  if (lref >= 0) {
    EXPECT_GT(laminate.time[lref], debris.time[ref]);
  }
}

TEST(Settle, AGrainStillInContactKeepsTheRunGoing) {
  // A grain at 10 m/s flies 0.3 mm to the block (30 us) and touches it for far longer than the
  // 1 us window (breaking a few bonds early on); with the energy not checked the run settles when
  // the grain has come 0.1 spacings off the body, moving away: the reference's step, after the
  // last contact, the grain the last condition to hold. Neither its approach nor its contact
  // stops the run.
  const Scenario sc = test::scenario(
      grain_on_block("-10 m/s", "window: 1 us, break_fraction: 0, kinetic_fraction: 1, clearance: 0.1", 0.3));
  const Trace tr = run_watched(sc);
  const auto [ref, got] = first_settled(tr);
  ASSERT_GE(ref, 0);
  EXPECT_EQ(got, ref);
  double first_contact = -1;
  for (size_t k = 0; k < tr.time.size() && first_contact < 0; ++k)
    if (tr.contact[k]) first_contact = tr.time[k];
  EXPECT_GT(first_contact, 20 * sc.time.settle_window) << "a long approach (else this test shows nothing)";
  EXPECT_GT(tr.last_contact - first_contact, 5 * sc.time.settle_window) << "a long contact";
  EXPECT_GT(tr.time[ref], tr.last_contact);
  const auto& before = tr.ref[previous_check(tr, ref)];
  EXPECT_TRUE(before.quiet && !before.grains_clear) << "the grain held the stop back";
  for (long k = 0; k < ref; ++k) EXPECT_FALSE(tr.settled[k]) << "step " << k;
}

TEST(Settle, TheAverageWindowIsTheLastPartOfTheRunAsItRan) {
  // A free box moving at v: no bonds break and nothing touches it, so with the energy not checked
  // it settles after one window, T = 100 us (time.end 400 us). |u| = v t, whose average over the
  // last w of [0, T] is v T (1 - w/2): the window of the run's own length, not of time.end.
  const double v = 2.0, w = 0.25;
  const Scenario sc = test::scenario(test::box_yaml(
      3, 3, 3, 1e-3, "gelcoat", "  initial_velocity: [{type: uniform, velocity: [0, 2 m/s, 0], region: {type: all}}]",
      fmt::format("metrics: {{average_window: {}}}\ntime: {{end: 400 us, stop_when: settled, settle: {{window: 100 us, "
                  "kinetic_fraction: 1}}}}",
                  w)));
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  SettleWatch watch(sc);
  sampler.take_row();
  watch.row(sim, sampler);
  while (!watch.step(sim, sampler)) {
    ASSERT_LT(sim.system().time, sc.time.end);
    sim.step(sc.time.end);
    sampler.step();
  }
  const Sample& s = sampler.take_row();
  const double T = sim.system().time, dt = sim.time_step().dt;
  EXPECT_NEAR(T, 100e-6, dt);
  EXPECT_NEAR(watch.settled_time(), T, 1e-15);
  ASSERT_LT(dt, 0.02 * w * T);
  EXPECT_NEAR(s.mean_displacement_free_average, v * T * (1 - w / 2), v * dt);
}
