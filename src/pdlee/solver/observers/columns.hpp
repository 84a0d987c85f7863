#pragma once
// The time series' columns, one table (columns.cpp): each row gives a column's name, unit, format,
// where it goes in summary.json, its getter and a one-line description. timeseries.csv, the
// summary's metrics and energy, and docs/outputs.md (`pdlee columns`) are all made from it.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdlee/analysis/impactors.hpp"
#include "pdlee/analysis/metrics.hpp"

namespace pdlee {

enum class ColumnFormat { Count, Real6, Real10 };  // an integer, 6 or 10 significant digits
enum class InSummary { No, Final, Peak };          // the value of the last row, the largest of all rows
enum class ColumnFamily { One, PerInterface, PerLayer };

struct ColumnSpec {
  const char* name;  // in a family, "{}" is the interface's or the layer's name
  const char* unit;
  ColumnFormat format;
  InSummary summary;
  const char* section;  // of summary.json: "metrics" or "energy"
  ColumnFamily family;
  double (*get)(const Sample&, size_t member);  // member: the interface or layer
  const char* description;
};
const std::vector<ColumnSpec>& column_specs();

struct Column {
  std::string name;
  const ColumnSpec* spec;
  size_t member;
  [[nodiscard]] double value(const Sample& s) const { return spec->get(s, member); }
  [[nodiscard]] std::string text(double v) const;             // as timeseries.csv writes it
  [[nodiscard]] nlohmann::ordered_json json(double v) const;  // as summary.json writes it
};
// The table's columns for a body: the families expanded over its interfaces and layers.
std::vector<Column> expand_columns(const BodyGroups& g);

// summary.json impactors[]: one row per key, for each grain (the getter returns a discarded value
// for a key the grain does not have, e.g. aim_point when not aimed).
struct ImpactorKeySpec {
  const char* name;
  const char* unit;
  nlohmann::ordered_json (*get)(const ImpactorLog::Row&);
  const char* description;
};
const std::vector<ImpactorKeySpec>& impactor_keys();

// docs/outputs.md: the column table and the impactor key table as Markdown.
std::string columns_markdown();

}  // namespace pdlee
