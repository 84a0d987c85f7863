#pragma once
// The per-particle fields pdlee writes into the VTU snapshots (output.fields) and draws
// (output.images[].field): one table of name, components, unit, description and getter behind the
// schema's choices, the loader's checks, the VTU writer, the renderer and the docs. A new field is
// one row in field_table.cpp (docs/extending.md).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pdlee {

class Simulation;
struct Fields;

// What the getters read: the state, the observers' fields of this sample, and the spheres' force on
// each particle summed per particle (3 n, x y z; empty without spheres).
struct FieldSource {
  const Simulation& sim;
  const Fields& fields;
  std::vector<double> contact_force;
};
// with_contact_force: sum the spheres' force per particle (only for the fields that read it)
FieldSource make_field_source(const Simulation& sim, const Fields& fields, bool with_contact_force);

struct FieldInfo {
  std::string_view name;         // the scenario's choice and the VTU array's name
  int components = 1;            // 1, 3 (x y z) or 9 (a symmetric tensor, row by row: xx xy xz yx ...)
  std::string_view unit;         // SI; "1" for a dimensionless one
  std::string_view description;  // one line, for the docs and the schema
  // "material" or "layer": integer indices into the body's names of those (the VTU carries the
  // names as field data, the pictures a legend); empty for a physical quantity
  std::string_view categories;
  bool needs_spheres = false;           // exists only with DEM spheres (left out of the VTU without them)
  double range_min = 0, range_max = 0;  // a picture's default colour range when range_max > range_min
  double (*value)(const FieldSource&, std::size_t i, int component) = nullptr;
};

const std::vector<FieldInfo>& field_table();
const FieldInfo* find_field(std::string_view name);  // null if there is none of that name
std::vector<std::string> field_names();              // in table order
std::string_view component_name(const FieldInfo& f, int c);
// What a picture colours by: the value, a vector's magnitude, a tensor's von Mises stress; and the
// colour bar's caption with the unit.
double picture_value(const FieldInfo& f, const FieldSource& src, std::size_t i);
std::string picture_label(const FieldInfo& f);
// The fields as a Markdown table (docs/scenario-reference.md, through `pdlee schema`).
std::string fields_markdown();

}  // namespace pdlee
