// Simulation::state (checkpoints): a simulation built again from its scenario and given the state
// of another at step N continues bit for bit as that one does, whatever the physics in play: the
// grains' contact histories and lists, the short-range contact's list, the plastic law's sets,
// the LAMMPS rule's s0, indenters, absorbing layers, clamped and driven particles, fracture.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "pdlee/core/archive.hpp"
#include "pdlee/scenario/scenario.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {
namespace {

std::string saved(Simulation& s) {
  std::string out;
  StateArchive a(&out);
  s.state(a);
  return out;
}

void run(Simulation& s, int steps, double t_end) {
  for (int k = 0; k < steps && s.system().time < t_end * (1 - 1e-12); ++k) s.step(t_end);
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

struct Case {
  const char* file;
  std::vector<Override> overrides;
  int first, then;  // steps before the checkpoint, and after it
};

class ResumedSimulation : public ::testing::TestWithParam<Case> {};

TEST_P(ResumedSimulation, ContinuesBitForBitAsTheUninterruptedOne) {
  const Case& c = GetParam();
  const Scenario sc = load_scenario(std::string(PDLEE_SOURCE_DIR) + "/" + c.file, c.overrides);
  const double t_end = sc.time.end;
  Simulation a(sc);
  run(a, c.first, t_end);
  const std::string at_checkpoint = saved(a);
  run(a, c.then, t_end);

  Simulation b(sc);  // built again, then given a's state at the checkpoint
  {
    StateArchive r{std::string_view(at_checkpoint)};
    b.state(r);
    EXPECT_TRUE(r.at_end());
  }
  EXPECT_EQ(saved(b), at_checkpoint) << "reading and writing again changes the state";
  run(b, c.then, t_end);

  EXPECT_EQ(a.system().step, b.system().step);
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(same_bits(a.body().u[d], b.body().u[d])) << "u[" << d << "]";
    EXPECT_TRUE(same_bits(a.body().v[d], b.body().v[d])) << "v[" << d << "]";
  }
  EXPECT_TRUE(same_bits(a.body().bond_code, b.body().bond_code));
  EXPECT_EQ(a.broken_this_run(), b.broken_this_run());
  const Energies ea = a.energies(), eb = b.energies();
  EXPECT_EQ(std::memcmp(&ea, &eb, sizeof ea), 0) << "energies " << ea.total() << " vs " << eb.total();
  // everything else a later step reads: contact lists and histories, books, the step controller
  EXPECT_TRUE(saved(a) == saved(b)) << "the full states differ after the resumed steps";
  // and the run did something worth checking
  EXPECT_GT(a.system().step, c.first);
}

std::string name_of(const ::testing::TestParamInfo<Case>& p) {
  std::string f = p.param.file;
  f = f.substr(f.rfind('/') + 1);
  f = f.substr(0, f.find('.'));
  return f + "_" + std::to_string(p.index);
}

// (small and fast: each case runs in well under a second)
INSTANTIATE_TEST_SUITE_P(
    Physics, ResumedSimulation,
    ::testing::Values(
        // a grain on a fracturing block: Hertz-Mindlin histories, the adaptive step, absorbing layers
        Case{"tests/fixtures/good/grain_settles.yaml", {}, 700, 500},
        // the plastic compression law's sets, a three-layer plate, clamped particles, fracture
        Case{"tests/fixtures/good/fracture_plate.yaml", {{"pd.compression", "plastic"}}, 40, 40},
        // driven particles (a velocity boundary) instead of an initial velocity
        Case{"tests/fixtures/good/fracture_plate.yaml",
             {{"target.boundary[0].type", "velocity"}, {"target.boundary[0].velocity", "[0, 20 m/s, 0]"}},
             40,
             40},
        // the LAMMPS rule's s0 and a moving indenter
        Case{"scenarios/compat/lammps_peri_pmb.yaml", {}, 30, 30}),
    name_of);

TEST(StateArchive, RefusesATruncatedOrForeignState) {
  const Scenario sc = load_scenario(std::string(PDLEE_SOURCE_DIR) + "/tests/fixtures/good/fracture_plate.yaml");
  Simulation a(sc);
  run(a, 5, sc.time.end);
  const std::string s = saved(a);
  Simulation b(sc);
  StateArchive cut{std::string_view(s).substr(0, s.size() / 2)};
  EXPECT_THROW(b.state(cut), CheckpointError);
  // a sparse array's size is bounded by the run's (the bytes cannot bound it: the fuzzer's
  // out-of-memory finding, fuzz/corpus/checkpoint/regression_sparse_size_oom)
  {
    std::string big;
    StateArchive w(&big);
    std::vector<double> v(3, 1.0);
    w.sparse(v, 3);
    big.replace(0, 8, std::string("\xff\xff\xff\xff\xff\x00\x00\x00", 8));  // (its size: ~1e12)
    std::vector<double> r;
    StateArchive in{std::string_view(big)};
    EXPECT_THROW(in.sparse(r, 1000), CheckpointError);
  }
  // a flag is a byte of 0 or 1: any other is refused, not loaded as a bool (undefined behaviour:
  // the fuzzer's finding, fuzz/corpus/checkpoint/regression_invalid_bool)
  {
    const std::string bad("\x27", 1);
    StateArchive in{std::string_view(bad)};
    bool flag = false;
    EXPECT_THROW(in(flag), CheckpointError);
  }
  // another body (a different spacing) is refused by its particle count, not read out of step
  const Scenario other = load_scenario(std::string(PDLEE_SOURCE_DIR) + "/tests/fixtures/good/fracture_plate.yaml",
                                       {{"target.spacing", "2 mm"}});
  Simulation c(other);
  StateArchive r{std::string_view(s)};
  try {
    c.state(r);
    FAIL() << "a state of another body was read";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("particle count"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pdlee
