#pragma once
// The time series' columns, one table (columns.cpp): each row gives a column's name, unit, format,
// where it goes in summary.json, its getter and a one-line description. timeseries.csv, the
// summary's metrics and energy, and docs/outputs.md (`pdlee columns`) are all made from it.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdlee/analysis/impact_records.hpp"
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

// summary.json impacts[] (analysis/impact_records.hpp): per impact, the record's own keys (this
// table), then every column in_impact_record keeps, under its name, as the time-series row at the
// record has it but for the per-particle maxima, which are those since the previous record.
struct ImpactKeySpec {
  const char* name;
  const char* unit;
  nlohmann::ordered_json (*get)(const ImpactRecords::Record&, size_t number);  // number: 1, 2, ...
  const char* description;
};
const std::vector<ImpactKeySpec>& impact_keys();
bool in_impact_record(const ColumnSpec& c);
nlohmann::ordered_json impacts_json(const std::vector<ImpactRecords::Record>& records,
                                    const std::vector<Column>& columns);

// docs/outputs.md: the column table and the impactor and impact key tables as Markdown.
std::string columns_markdown();

}  // namespace pdlee
