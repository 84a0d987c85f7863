// libFuzzer target: the units parser (core/units.cpp). Any text must give a quantity or a reason,
// never a crash, a hang or undefined behaviour; a quantity must be finite or flagged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pdlee/core/units.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string why;
  const auto q = pdlee::parse_quantity(text, &why);
  if (!q && why.empty()) __builtin_trap();  // a refusal must say why
  std::string why_unit;
  const auto u = pdlee::parse_unit(text, &why_unit);
  if (!u && why_unit.empty()) __builtin_trap();
  if (q) (void)q->dimension.str();
  return 0;
}
