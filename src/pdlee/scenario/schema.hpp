#pragma once
// The scenario schema as data: one table of keys with type, unit, range, default and help.
// The loader validates against it and docs/scenario-reference.md is generated from it.
#include <optional>
#include <string>
#include <vector>

#include "pdlee/core/units.hpp"

namespace pdlee {

enum class KeyType { Quantity, Number, Integer, Bool, String, Enum, Vec3, StringList, Map, List, Horizon };

struct KeySpec {
  std::string path;  // dotted; '*' = any user name (materials.*), '[]' = list element
  KeyType type;
  Dimension dimension = dim::none;  // for Quantity / Vec3
  std::string default_value;        // "" = no default (see `required`)
  bool required = false;
  std::optional<double> min, max;  // inclusive bounds in SI
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  // for Enum
  std::string help;
};

const std::vector<KeySpec>& schema();
const KeySpec* find_key(const std::string& pattern);
// Keys directly below `parent_pattern` (for "did you mean" and unknown-key checks).
std::vector<const KeySpec*> children_of(const std::string& parent_pattern);
// Markdown reference generated from the table.
std::string schema_markdown();

}  // namespace pdlee
