#pragma once
// `pdlee study FILE`: a base scenario run over the product of a few axes (swept keys or named
// variants), each case a `pdlee run` of its own, resumable, with the metrics of every case in one
// table and the paper's plots drawn by tools/study_report.py (docs/studies.md).
#include <optional>
#include <string>
#include <vector>

#include "pdlee/core/error.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct StudyValue {
  std::string label;                  // in case names and legends
  std::string text;                   // the value as written (one key), for the table
  std::vector<Override> overrides;    // what the value sets
  std::vector<SourceLocation> where;  // and where in the study file each was written
  std::optional<double> numeric;      // SI, when the value is a quantity
  std::optional<double> display;      // in the axis's unit
};

struct StudyAxis {
  std::string name, label, unit;
  double unit_factor = 1;  // SI per display unit
  std::vector<StudyValue> values;
  SourceLocation where;
};

struct StudyFigure {
  std::string y, unit, label, paper, trend;  // trend: increasing | decreasing | "" (none stated)
  double unit_factor = 1;
};

struct StudySpec {
  std::string file, dir, name, description, scenario;  // scenario: resolved against the study's folder
  std::vector<Override> set;                           // for every case
  std::vector<SourceLocation> set_where;
  std::vector<StudyAxis> axes;
  std::string plot_x, plot_panels;
  std::vector<std::string> plot_series;
  std::vector<StudyFigure> figures;
  std::vector<std::string> pictures;
  SourceLocation pictures_where;
};

struct StudyCase {
  std::string name;
  std::vector<size_t> index;        // the value of each axis
  std::vector<Override> overrides;  // study set, then each axis's, then --set, then the scale's
  std::vector<SourceLocation> where;
};

struct StudyOptions {
  std::string output_dir;         // default results/studies/<name>[_scale<F>]
  std::vector<Override> extra;    // --set: for every case, after the study's own
  std::vector<std::string> only;  // --only AXIS=LABEL[,LABEL..]: the cases with these values
  double scale = 1;               // --scale: spacing multiplied, horizon kept in spacings
  int jobs = 1, threads = 0;      // threads per case (0: the cores shared among the jobs)
  bool quiet = false, report = true, list_only = false, images = true;
  bool reuse = true;             // copy an identical completed run from a study beside this one
  double progress_every_s = 30;  // a line on the running cases this often (0: never)
};

// Reads and checks a study file; throws InputError naming the file, line and key.
StudySpec load_study(const std::string& path);
// The cases in order (the last axis varies fastest), each checked by loading its scenario.
std::vector<StudyCase> expand_study(const StudySpec& s, const StudyOptions& opt);
// Runs what is not done yet and writes study.csv, impacts.csv, study.json and the report; returns
// the exit code (0 all completed, 130 interrupted, 3 a case failed).
int run_study(const StudySpec& s, const StudyOptions& opt);

}  // namespace pdlee
