// libFuzzer target: the scenario loader (scenario/load.cpp) on any text. It must load a valid
// scenario or throw InputError naming the place; any other exception, a crash, a hang or
// undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pdlee/core/error.hpp"
#include "pdlee/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 20000) return -1;  // (scenarios are small; longer inputs only slow the search)
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)pdlee::load_scenario_text(text, "fuzz.yaml");
  } catch (const pdlee::InputError&) {
  }
  return 0;
}
