// The pdlee command: run, check, study, schema, columns, --version.
#include <fmt/format.h>
#include <omp.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "pdlee/core/error.hpp"
#include "pdlee/core/version.hpp"
#include "pdlee/scenario/scenario.hpp"
#include "pdlee/scenario/schema.hpp"
#include "pdlee/solver/observers/columns.hpp"
#include "pdlee/solver/run.hpp"
#include "pdlee/solver/simulation.hpp"
#include "pdlee/study/study.hpp"

using namespace pdlee;

int main(int argc, char** argv) {
  CLI::App app{
      "pdlee: hybrid peridynamics-DEM simulator of solid-particle erosion on wind-turbine blade leading edges"};
  app.set_version_flag("--version", std::string("pdlee ") + kVersion);
  app.require_subcommand(1);

  std::string file, outdir, progress = "auto", state;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false, no_images = false;

  auto* run = app.add_subcommand("run", "Run a scenario and write results/<name>/");
  run->add_option("scenario", file, "Scenario YAML file")->required();
  run->add_option("-o,--output", outdir, "Output folder (default results/<name>)");
  run->add_option("--set", sets, "Override a key: --set time.end=\"10 us\" (repeatable)");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 4096));
  run->add_flag("-q,--quiet", quiet, "Print nothing but errors");
  run->add_option("--progress", progress, "auto | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  run->add_option("--state", state, "Write the final binary state (for bit-for-bit comparisons)");
  run->add_flag("--no-images", no_images, "Skip the PNG pictures");

  auto* check = app.add_subcommand("check", "Validate a scenario and print derived values without running");
  check->add_option("scenario", file, "Scenario YAML file")->required();
  check->add_option("--set", sets, "Override a key (repeatable)");

  StudyOptions sopt;
  auto* study =
      app.add_subcommand("study", "Run a study (a scenario over swept keys) and write results/studies/<name>/");
  study->add_option("study", file, "Study YAML file (docs/studies.md)")->required();
  study->add_option("-o,--output", sopt.output_dir, "Output folder (default results/studies/<name>)");
  study->add_option("--set", sets, "Override a key in every case (repeatable)");
  study->add_option("--scale", sopt.scale, "Run at F times the spacing (sizes kept), e.g. 2 for a quick look")
      ->check(CLI::Range(0.01, 100.0));
  study->add_option("--jobs", sopt.jobs, "Cases run at once (default 1)")->check(CLI::Range(1, 256));
  study->add_option("--threads", sopt.threads, "OpenMP threads per case (default: the cores shared among the jobs)")
      ->check(CLI::Range(1, 4096));
  study->add_flag("-q,--quiet", sopt.quiet, "Print nothing but errors");
  study->add_option("--only", sopt.only, "Only the cases with these values: --only set=replication (repeatable)");
  study->add_flag("--list", sopt.list_only, "List the cases and their overrides, run nothing");
  bool no_report = false, study_no_images = false;
  study->add_flag("--no-images", study_no_images, "The cases draw no pictures");
  study->add_flag("--no-report", no_report, "Write study.csv only, no plots or report.md");
  bool no_reuse = false;
  study->add_flag("--no-reuse", no_reuse,
                  "Run every case here, even one whose identical run a study beside this one has");

  auto* schema_cmd = app.add_subcommand("schema", "Print the scenario key reference (Markdown)");
  auto* columns_cmd = app.add_subcommand("columns", "Print the time-series columns and summary metrics (Markdown)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitInput;
  }

  if (*schema_cmd) {
    std::cout << schema_markdown();
    return 0;
  }
  if (*columns_cmd) {
    std::cout << columns_markdown();
    return 0;
  }
  if (threads > 0) omp_set_num_threads(threads);
  try {
    std::vector<Override> ov;
    for (const auto& s : sets) ov.push_back(parse_override(s));
    if (*study) {
      sopt.extra = ov;
      sopt.report = !no_report;
      sopt.images = !study_no_images;
      sopt.reuse = !no_reuse;
      return run_study(load_study(file), sopt);
    }
    Scenario sc = load_scenario(file, ov);
    if (*check) {
      PdBody b = build_body(sc);
      if (!sc.impactors.empty()) Simulation probe(sc, b);  // the start-up checks of a run (overlaps)
      TimeStepInfo ts = choose_time_step(sc, stable_time_step(b));
      fmt::print("{}: valid scenario '{}'\n", file, sc.name);
      std::cout << derived_yaml(sc, b, ts, false);
      return 0;
    }
    install_interrupt_handler();
    RunOptions opt;
    opt.output_dir = outdir;
    opt.quiet = quiet;
    opt.state_file = state;
    opt.write_images = !no_images;
    opt.progress = progress == "bar"     ? RunOptions::Progress::Bar
                   : progress == "lines" ? RunOptions::Progress::Lines
                   : progress == "none"  ? RunOptions::Progress::None
                                         : RunOptions::Progress::Auto;
    RunResult r = run_scenario(sc, opt);
    if (r.status == "interrupted")
      fmt::print(stderr, "pdlee: interrupted; every file in {} is complete\n", r.output_dir);
    if (r.status == "numerical_failure")
      fmt::print(stderr,
                 "pdlee: error: the state became non-finite (unstable step?); the last good snapshot is kept in {}\n",
                 r.output_dir);
    return r.exit_code;
  } catch (const InputError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return kExitInput;
  } catch (const IoError& e) {
    fmt::print(stderr, "pdlee: I/O error: {}\n", e.what());
    return kExitIo;
  } catch (const NumericalError& e) {
    fmt::print(stderr, "pdlee: numerical error: {}\n", e.what());
    return kExitNumerical;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "pdlee: error: out of memory (try a larger target.spacing)\n");
    return kExitNumerical;
  } catch (const std::exception& e) {
    fmt::print(stderr, "pdlee: internal error: {}\n", e.what());
    return 1;
  }
}
