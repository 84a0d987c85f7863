// The pdlee command: run, check, study, schema, columns, --version.
#include <fmt/format.h>
#include <omp.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/error.hpp"
#include "pdlee/core/version.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/scenario/scenario.hpp"
#include "pdlee/scenario/schema.hpp"
#include "pdlee/solver/observers/columns.hpp"
#include "pdlee/solver/preflight.hpp"
#include "pdlee/solver/run.hpp"
#include "pdlee/solver/simulation.hpp"
#include "pdlee/study/study.hpp"

using namespace pdlee;

namespace {

// A run completes by writing summary.json and then removing its checkpoints: with none left and a
// completed summary there is nothing to resume (the process may have been killed on its way out).
bool run_already_complete(const std::string& dir) {
  return checkpoint_files(dir).empty() && summary_says_completed(dir);
}

}  // namespace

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
  std::string resume_dir;
  RunOptions ropt;
  auto* scenario_opt =
      run->add_option("scenario", file, "Scenario YAML file (with --resume: DIR/resolved.yaml if left out)");
  run->add_option("-o,--output", outdir, "Output folder (default results/<name>)");
  auto* resume_opt =
      run->add_option("--resume", resume_dir, "Continue the run in DIR from its newest checkpoint (DIR/checkpoint/)");
  run->add_option("--checkpoint-steps", ropt.checkpoint_steps, "A checkpoint every N steps (default: by time only)")
      ->check(CLI::Range(1L, 1L << 50));
  run->add_option("--checkpoint-minutes", ropt.checkpoint_minutes,
                  "A checkpoint every M minutes of wall time (default 10; 0: not by time)")
      ->check(CLI::Range(0.0, 1e9));
  run->add_option("--checkpoint-keep", ropt.checkpoint_keep, "Checkpoints kept (default 2)")
      ->check(CLI::Range(1, 1000));
  run->add_flag("--overwrite", ropt.overwrite,
                "Start again in a folder that holds an interrupted run with a checkpoint (else refused)");
  run->add_flag("--yes", ropt.yes,
                "Run what pdlee check warns is far beyond the usual (a day or more, a grain larger than the target) "
                "or above the available memory");
  bool no_checkpoints = false;
  run->add_flag("--no-checkpoints", no_checkpoints, "Write no checkpoint, not even when interrupted");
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
    if (*run && resume_opt->count()) {
      if (!outdir.empty() && outdir != resume_dir)
        throw InputError({"command line"}, "--output", "--resume DIR continues the run in DIR: leave out --output");
      outdir = resume_dir;
      if (!std::filesystem::exists(resume_dir + "/resolved.yaml"))
        throw InputError({"command line"}, "--resume", resume_dir + " holds no run (no resolved.yaml)");
      if (!scenario_opt->count()) file = resume_dir + "/resolved.yaml";
    } else if (*run && !scenario_opt->count()) {
      throw InputError({"command line"}, "scenario", "name the scenario file to run (or --resume DIR)");
    }
    Scenario sc = load_scenario(file, ov);
    if (*check) {
      PdBody b = build_body(sc);
      std::optional<Simulation> probe;  // the start-up checks of a run (overlaps), the contact limit
      if (!sc.impactors.empty()) probe.emplace(sc, b);
      TimeStepInfo ts = choose_time_step(sc, stable_time_step(b));
      fmt::print("{}: valid scenario '{}'\n", file, sc.name);
      std::cout << derived_yaml(sc, b, ts, false);
      Preflight pre;
      run_preflight(sc, b, ts, omp_get_max_threads(), pre,
                    probe ? probe->contact_limit() : std::numeric_limits<double>::infinity());
      fmt::print("{}\n", describe(pre));
      for (const auto& f : pre.findings) fmt::print("warning: {} (pdlee run refuses it without --yes)\n", f);
      for (const auto& w : pre.warnings) fmt::print("warning: {}\n", w);
      return 0;
    }
    install_interrupt_handler();
    if (*run && resume_opt->count() && run_already_complete(resume_dir)) {
      remove_checkpoints(resume_dir);  // (what a process killed while removing them left)
      fmt::print("pdlee: {} holds a completed run (summary.json); nothing to resume\n", resume_dir);
      return kExitOk;
    }
    RunOptions opt = ropt;
    opt.resume = resume_opt->count() > 0;
    opt.checkpoints = !no_checkpoints;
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
      fmt::print(stderr, "pdlee: interrupted; every file in {} is complete{}\n", r.output_dir,
                 opt.checkpoints ? fmt::format("; continue it with: pdlee run --resume {}", r.output_dir) : "");
    if (r.status == "numerical_failure")
      fmt::print(stderr,
                 "pdlee: error: stopped by a guard: {}.\npdlee: likely cause: {}.\npdlee: the last good snapshot and "
                 "checkpoints are kept in {}; summary.json says why\n",
                 r.failure, r.failure_cause, r.output_dir);
    return r.exit_code;
  } catch (const InputError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return kExitInput;
  } catch (const CheckpointError& e) {
    fmt::print(stderr, "pdlee: cannot resume: {}\n", e.what());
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
