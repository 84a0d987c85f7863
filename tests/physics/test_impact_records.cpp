// The records of repeated impacts (section 5.5, Figs. 28-29; analysis/impact_records.hpp) on a
// small block struck by three grains one after another: each is taken at the step its definition
// names (the next grain's first contact, the end of the run), is the state just before that grain's
// impact (the same bits as a run without it), agrees with the metrics computed at that step and
// with the time series' row there, and the mass removed never decreases from one to the next.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "helpers.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/solver/observers/observer.hpp"
#include "pdlee/solver/run.hpp"

using namespace pdlee;

namespace {

constexpr double kSpeed = 50;        // m/s, straight down
constexpr double kSpacing = 25e-6;   // s between the grains' arrivals (each has left before the next)
constexpr double kFirstGap = 20e-6;  // m between the first grain and the surface z = 0 at t = 0

// A 12 x 12 x 4 mm gelcoat block (1 mm lattice, brittle: s_c = 5e-4, clamped underneath), its top
// z = 0 struck at x = -3, 0 and 3 mm by 2 mm grains arriving kSpacing apart (the later ones start
// higher up by kSpeed kSpacing), listed in the order `order` gives; the fixed step keeps the steps
// the same whichever grains are there. Side by side, the grains do not meet in flight.
std::string three_grains(const std::vector<int>& which, const std::vector<int>& order = {0, 1, 2},
                         double end = 3 * kSpacing) {
  std::string grains;
  for (int k : order) {
    if (std::find(which.begin(), which.end(), k) == which.end()) continue;
    const double z = 1e-3 + kFirstGap + k * kSpeed * kSpacing;  // radius + gap over the particles' envelope
    grains += fmt::format("  - {{material: sand, diameter: 2 mm, position: [{}, 0, {}], velocity: [0, 0, {}]}}\n",
                          (k - 1) * 3e-3, z, -kSpeed);
  }
  return fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33, critical_stretch: 5e-4}}
target:
  shape: {{type: box, min: [-6 mm, -6 mm, -4 mm], max: [6 mm, 6 mm, 0]}}
  lattice_origin: [0.5 mm, 0.5 mm, 0.5 mm]
  spacing: 1 mm
  material: gelcoat
  boundary: [{{type: clamped, region: {{type: box, min: [-1, -1, -1], max: [1, 1, -3 mm]}}}}]
impactors:
{}contact: {{restitution: 0.5, friction: 0.3}}
time: {{end: {}, step: 1e-8 s}}
output: {{snapshots: false}}
)",
                     grains, end);
}

nlohmann::json run_and_read(const Scenario& sc, const std::string& dir) {
  RunOptions opt;
  opt.output_dir = dir;
  opt.quiet = true;
  opt.progress = RunOptions::Progress::None;
  opt.write_images = false;
  EXPECT_EQ(run_scenario(sc, opt).exit_code, 0);
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in);
}

// timeseries.csv as a map from the step to its row (column name -> text)
std::map<long, std::map<std::string, std::string>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  std::map<long, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> r;
    size_t k = 0;
    for (std::string c; std::getline(ls, c, ',') && k < head.size(); ++k) r[head[k]] = c;
    rows[std::stol(r.at("step"))] = r;
  }
  return rows;
}

struct Replay {
  std::vector<long> first_touch;                // per grain (list index): the step it first touched the target
  std::map<long, Sample> at;                    // the samples at the asked-for steps
  std::map<long, std::vector<double>> u;        // and the displacements there (x, y, z of each particle)
  std::map<long, std::vector<uint16_t>> bonds;  // and the bond codes
  std::vector<Simulation::StepPeaks> peaks;     // of every step (index: step - 1)
};

// Steps the scenario by hand, sampling at the given steps and, with capture >= 0, at the step in
// which that grain first touches the target and the step after; to the end of the run, or with
// `until_done` only until the last of those.
Replay replay(const Scenario& sc, std::set<long> sample_at, int capture = -1, bool until_done = false) {
  Simulation sim(sc);
  Sampler sampler(sim, sc.damage_threshold);
  Replay r;
  r.first_touch.assign(sim.system().spheres.size(), -1);
  while (sim.system().time < sc.time.end * (1 - 1e-12)) {
    sim.step(sc.time.end);
    sampler.step();
    const long s = sim.system().step;
    r.peaks.push_back(sim.step_peaks());
    const auto& st = sim.sphere_contact().sphere_states();
    for (size_t k = 0; k < st.size(); ++k)
      if (r.first_touch[k] < 0 && st[k].pd_contacts > 0) {
        r.first_touch[k] = s;
        if (static_cast<int>(k) == capture) sample_at.insert({s, s + 1});
      }
    if (sample_at.count(s)) {
      r.at[s] = sampler.take_row();
      const PdBody& b = sim.body();
      for (int d = 0; d < 3; ++d) r.u[s].insert(r.u[s].end(), b.u[d].begin(), b.u[d].end());
      r.bonds[s] = b.bond_code;
    }
    const bool captured = capture < 0 || r.first_touch[capture] >= 0;
    if (until_done && captured && (sample_at.empty() || s >= *sample_at.rbegin())) break;
  }
  return r;
}

struct TempDir {
  std::string path = (std::filesystem::temp_directory_path() /
                      fmt::format("pdlee_impact_records_{}_{}", getpid(),
                                  ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                         .string();
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST(ImpactRecords, AreTakenAsTheNextGrainArrivesAndAgreeWithTheMetricsThere) {
  const Scenario sc = test::scenario(three_grains({0, 1, 2}, {2, 0, 1}));  // listed out of arrival order
  TempDir tmp;
  const nlohmann::json sum = run_and_read(sc, tmp.path);
  const auto& rec = sum.at("impacts");
  ASSERT_EQ(rec.size(), 3u);
  // The arrival order (grain x = -3 mm first) is list order 1, 2, 0.
  const std::vector<size_t> arrival = {1, 2, 0};
  std::set<long> steps;
  for (const auto& r : rec) steps.insert(r.at("step").get<long>());
  const Replay rp = replay(sc, steps);
  const auto rows = read_rows(tmp.path + "/timeseries.csv");
  double mass = 0;
  long from = 0;  // the previous record's step
  for (size_t k = 0; k < 3; ++k) {
    const auto& r = rec[k];
    SCOPED_TRACE(fmt::format("impact {}", k + 1));
    EXPECT_EQ(r.at("impact").get<size_t>(), k + 1);
    ASSERT_EQ(r.at("impactor").get<size_t>(), arrival[k]);
    const long first = rp.first_touch[arrival[k]];
    ASSERT_GT(first, 0);
    EXPECT_NEAR(r.at("first_contact_time").get<double>(), first * 1e-8, 1e-15);
    // taken at the step in which the next grain first touched, or at the run's last step
    const long at = r.at("step").get<long>();
    if (k < 2) {
      EXPECT_EQ(r.at("taken"), "next_impact");
      EXPECT_EQ(at, rp.first_touch[arrival[k + 1]]);
      // the grains arrive kSpacing apart: the records are that far apart too, but that the surface
      // the next one meets has moved (by up to 50 um = 1 us of flight: the waves of the impacts before)
      EXPECT_NEAR(r.at("time").get<double>() - r.at("first_contact_time").get<double>(), kSpacing, 1e-6);
    } else {
      EXPECT_EQ(r.at("taken"), "end_of_run");
      EXPECT_EQ(at, static_cast<long>(rp.peaks.size()));
    }
    // the state there: the metrics computed at that step, and the time series' row of that step
    const Sample& s = rp.at.at(at);
    EXPECT_EQ(r.at("mass_removed").get<double>(), s.mass_removed);
    EXPECT_EQ(r.at("removed_particles").get<uint64_t>(), s.removed_particles);
    EXPECT_EQ(r.at("damaged_particles").get<uint64_t>(), s.damaged_particles);
    EXPECT_EQ(r.at("broken_bonds").get<uint64_t>(), s.broken_bonds);
    EXPECT_EQ(r.at("mean_displacement_free").get<double>(), s.mean_displacement_free);
    EXPECT_EQ(r.at("crater_depth").get<double>(), s.crater_depth);
    EXPECT_EQ(r.at("detached_mass").get<double>(), s.detached_mass);
    ASSERT_TRUE(rows.count(at)) << "a row of timeseries.csv at the record's step";
    EXPECT_EQ(rows.at(at).at("mass_removed"), fmt::format("{:.10g}", s.mass_removed));
    EXPECT_EQ(rows.at(at).at("broken_bonds"), fmt::format("{}", s.broken_bonds));
    // the per-particle peaks: the largest of the steps since the previous record
    Simulation::StepPeaks most;
    for (long q = from + 1; q <= at; ++q) {
      const auto& p = rp.peaks[q - 1];
      most.force = std::max(most.force, p.force);
      most.von_mises = std::max(most.von_mises, p.von_mises);
      most.contact_force = std::max(most.contact_force, p.contact_force);
    }
    EXPECT_EQ(r.at("peak_force_per_particle").get<double>(), most.force);
    EXPECT_NEAR(r.at("peak_von_mises_per_particle").get<double>() / most.von_mises, 1.0, 1e-9);
    EXPECT_EQ(r.at("peak_contact_force_per_particle").get<double>(), most.contact_force);
    EXPECT_LE(r.at("max_force_per_particle").get<double>(), most.force);
    EXPECT_GT(most.contact_force, 0) << "the grain touched within the interval";
    // each grain came back before the next arrived
    EXPECT_EQ(r.at("rebound_status"), "rebounded");
    EXPECT_GT(r.at("restitution_normal").get<double>(), 0);
    // the mass removed never decreases (the first impact removes some: else this shows nothing)
    EXPECT_GE(s.mass_removed, mass);
    if (k == 0) {
      EXPECT_GT(s.mass_removed, 0);
    }
    mass = s.mass_removed;
    from = at;
  }
  EXPECT_GT(rec[2].at("broken_bonds").get<uint64_t>(), rec[0].at("broken_bonds").get<uint64_t>());
}

TEST(ImpactRecords, TheRecordIsTheStateJustBeforeTheNextImpact) {
  // The record of impact 2 is taken in the step the third grain first touches. Without that grain,
  // the body is the same to the bit at that step (its first force has moved no particle and broken
  // no bond), and differs from the next step on.
  const Scenario all = test::scenario(three_grains({0, 1, 2})), two = test::scenario(three_grains({0, 1}));
  const Replay a = replay(all, {}, /*capture=*/2, /*until_done=*/true);
  const long at = a.first_touch[2];
  ASSERT_GT(at, a.first_touch[1]);
  const Replay b = replay(two, {at, at + 1}, -1, true);
  EXPECT_TRUE(a.u.at(at) == b.u.at(at)) << "the displacements at the record's step";
  EXPECT_TRUE(a.bonds.at(at) == b.bonds.at(at)) << "the bonds at the record's step";
  EXPECT_EQ(a.at.at(at).mass_removed, b.at.at(at).mass_removed);
  EXPECT_FALSE(a.u.at(at + 1) == b.u.at(at + 1)) << "one step later the third grain has pushed the surface";
}

TEST(ImpactRecords, OneGrainHasOneRecordTheEndOfTheRun) {
  const Scenario sc = test::scenario(three_grains({0}, {0}, kSpacing));
  TempDir tmp;
  const nlohmann::json sum = run_and_read(sc, tmp.path);
  ASSERT_EQ(sum.at("impacts").size(), 1u);
  const auto& r = sum.at("impacts")[0];
  EXPECT_EQ(r.at("taken"), "end_of_run");
  for (const char* key : {"mass_removed", "broken_bonds", "mean_displacement_free", "crater_depth",
                          "peak_von_mises_per_particle", "peak_force_per_particle"})
    EXPECT_EQ(r.at(key), sum.at("metrics").at(key)) << key;
}
