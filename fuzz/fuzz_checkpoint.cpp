// libFuzzer target: the checkpoint reader (io/checkpoint.cpp) and the state it holds
// (core/archive.hpp, Simulation::state) on any bytes. A file must be read or refused with a
// CheckpointError; a payload whose checksums hold (the fuzzer cannot forge them often, so the
// payload is also read without them) must be read into a simulation of a small scenario or
// refused, never crash, overrun a buffer or allocate without bound.
#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/error.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/scenario/scenario.hpp"
#include "pdlee/solver/simulation.hpp"

namespace {

// A 2 mm sand grain over a small fracturing gelcoat block: every part of the state (contact
// lists, grain histories, tiles) exists.
const char* kScenario = R"(
name: fuzz
materials:
  sand: {density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}
  gelcoat: {density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
target:
  shape: {type: box, min: [-2 mm, -2 mm, -2 mm], max: [2 mm, 2 mm, 0]}
  spacing: 0.5 mm
  material: gelcoat
impactors:
  - {material: sand, diameter: 1 mm, position: [0, 0, 0.8 mm], velocity: [0, 0, -70 m/s]}
time: {end: 1 us}
)";

// (built again every 64 inputs: a refused read leaves it torn, which later reads must survive too,
// but not for ever; a build takes tens of milliseconds)
pdlee::Simulation& simulation() {
  static const pdlee::Scenario sc = pdlee::load_scenario_text(kScenario, "fuzz.yaml");
  static std::unique_ptr<pdlee::Simulation> sim;
  static int uses = 0;
  if (!sim || ++uses % 64 == 0) sim = std::make_unique<pdlee::Simulation>(sc);
  return *sim;
}

}  // namespace

// PDLEE_FUZZ_WRITE_SEED=FILE: writes the state of the scenario after 30 steps to FILE (the
// corpus's seed, fuzz/corpus/checkpoint/state_30_steps) and exits.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("PDLEE_FUZZ_WRITE_SEED")) {
    pdlee::Simulation& s = simulation();
    for (int k = 0; k < 30; ++k) s.step();
    std::string out;
    pdlee::StateArchive a(&out);
    s.state(a);
    std::ofstream(seed, std::ios::binary) << out;
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // the file reader, from a file as pdlee reads it
  static const std::string path = "/tmp/pdlee_fuzz_checkpoint_" + std::to_string(getpid()) + ".ckpt";
  { std::ofstream(path, std::ios::binary) << bytes; }
  try {
    (void)pdlee::read_checkpoint_file(path);
  } catch (const pdlee::CheckpointError&) {
  }
  // the state reader on the bytes themselves, as if their checksums held
  try {
    pdlee::StateArchive a{std::string_view(bytes)};
    simulation().state(a);
  } catch (const pdlee::CheckpointError&) {
  }
  return 0;
}
