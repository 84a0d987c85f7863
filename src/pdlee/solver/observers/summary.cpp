// summary.json: the run's header, derived values, the columns' final values and peaks (columns.cpp),
// each observer's own part (summarize) and the timing; written once, atomically, at the end.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pdlee/core/version.hpp"
#include "pdlee/io/vtu.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

using Json = nlohmann::ordered_json;

Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

class Summary : public Observer {
 public:
  explicit Summary(const Observers& all) : all_(all) {}
  void start(Run& run) override { peak_.assign(run.columns.size(), 0.0); }
  void step(Run& run) override {
    const double dt = run.sim.time_step().dt;  // of the step just taken
    dt_min_ = std::min(dt_min_, dt);
    dt_max_ = std::max(dt_max_, dt);
  }
  void row(Run& run) override {
    const Sample& s = run.sampler.last_row();
    for (size_t k = 0; k < run.columns.size(); ++k) {
      const double v = run.columns[k].value(s);
      if (run.columns[k].spec->summary == InSummary::Peak) peak_[k] = rows_ ? std::max(peak_[k], v) : v;
    }
    ++rows_;
    for (int d = 0; d < 3; ++d) peak_indenter_ = std::max(peak_indenter_, std::abs(s.indenter_force[d]));
  }
  void state(Run&, StateArchive& a) override {
    a.tag("summary");
    a(peak_, rows_, peak_indenter_, dt_min_, dt_max_);
  }
  void finish(Run& run) override {
    Json j = header(run);
    derived(run, j["derived"]);
    metrics(run, j);
    for (const auto& o : all_) o->summarize(run, j);
    timing(run, j["timing"]);
    const std::string path = run.dir + "/summary.json";
    write_text_atomic(path, j.dump(2) + "\n");
    run.files.push_back({"summary", path, ""});
  }

 private:
  static Json header(const Run& run);
  void derived(const Run& run, Json& d) const;
  void metrics(const Run& run, Json& j) const;
  static void timing(const Run& run, Json& t);

  const Observers& all_;
  std::vector<double> peak_;
  long rows_ = 0;
  double peak_indenter_ = 0;
  double dt_min_ = std::numeric_limits<double>::infinity(), dt_max_ = 0;
};

Json Summary::header(const Run& run) {
  const PdBody& b = run.sim.body();
  Json j;
  j["pdlee_version"] = kVersion;
  j["scenario"] = run.sc.name;
  j["source"] = run.sc.source_file;
  j["included_files"] = run.sc.included_files;
  j["status"] = run.status;
  // why the run ended: at time.end, settled (time.stop_when: settled), interrupted, numerical_failure
  j["stop_reason"] = run.stop_reason;
  j["stop_time"] = run.sim.system().time;
  if (run.failed)  // (numerical_failure: a guard tripped; the last good snapshot and checkpoints are kept)
    j["failure"] = {{"reason", run.failure}, {"likely_cause", run.failure_cause}};
  if (run.resumed_from >= 0)  // (timing is of this process, which ran the steps after from_step)
    j["resumed"] = {
        {"from_step", run.resumed_from}, {"checkpoint", run.resumed_path}, {"earlier_wall_s", run.earlier_wall_s}};
  if (run.sc.time.stop_when_settled) j["settle"] = run.settle.summary();  // (only then watched)
  j["particles"] = b.n;
  j["bonds"] = b.bonds();
  const std::vector<size_t> per = particles_per_material(b);
  auto& pm = j["particles_per_material"];
  pm = Json::object();
  for (int m = 0; m < b.nmat; ++m) pm[run.sc.materials[m].name] = per[m];
  return j;
}

// The step as chosen for the start, and what the run did: with grains it adapts (time.adaptive),
// so the planned number of steps is given only for a fixed step.
void Summary::derived(const Run& run, Json& d) const {
  const PdBody& b = run.sim.body();
  const TimeStepInfo& ts = run.start_step;
  d["spacing"] = b.spacing;
  d["horizon"] = b.horizon;
  d["lattice_isotropic_ratio"] = b.sums.isotropic_ratio;
  d["lattice_uniaxial_ratio"] = b.sums.uniaxial_ratio;
  d["dt_stable"] = ts.stable;
  d["dt_initial"] = ts.dt;
  d["dt_initial_rule"] = ts.rule;
  const bool stepped = run.step() > 0;
  d["dt_min"] = stepped ? Json(dt_min_) : Json(nullptr);
  d["dt_max"] = stepped ? Json(dt_max_) : Json(nullptr);
  d["dt_last"] = stepped ? Json(run.sim.time_step().dt) : Json(nullptr);
  if (!run.sim.adaptive()) d["steps_planned"] = ts.steps;
  d["steps_run"] = run.step();
  for (const auto& p : b.derived) {
    Json q;
    q["micromodulus"] = p.micromodulus;
    q["critical_stretch"] = finite_or_null(p.critical_stretch);
    q["effective_youngs_modulus"] = p.effective_youngs_modulus;
    q["effective_fracture_energy"] = finite_or_null(p.effective_fracture_energy);
    if (std::isfinite(p.yield_stretch)) q["compressive_yield_stretch"] = p.yield_stretch;
    (p.a == p.b ? d["materials"] : d["interfaces"])[p.name] = q;
  }
}

// Every column the table puts in the summary, under its own name; then what is not a column.
void Summary::metrics(const Run& run, Json& j) const {
  j["metrics"]["damage_threshold"] = run.sc.damage_threshold;
  const MassConvention mc = run.sc.mass_convention;
  j["metrics"]["mass_convention"] = mc == MassConvention::Sphere ? "sphere"
                                    : mc == MassConvention::Cell ? "cell"
                                                                 : "particle";
  j["metrics"]["average_window"] = run.sc.average_window;
  const Sample& last = run.sampler.last_row();
  for (size_t k = 0; k < run.columns.size(); ++k) {
    const Column& c = run.columns[k];
    if (c.spec->summary == InSummary::No) continue;
    j[c.spec->section][c.name] = c.json(c.spec->summary == InSummary::Peak ? peak_[k] : c.value(last));
  }
  // The energy guard's books: E_0, the largest gain E - E_0 - W over the rows, and its fraction of
  // the larger of E_0 and the work W (which time.energy_tolerance bounds)
  const auto& eb = run.balance;
  j["energy_balance"] = {{"initial", eb.initial},
                         {"largest_gain", eb.largest_gain},
                         {"largest_gain_fraction", eb.scale > 0 ? Json(eb.largest_gain / eb.scale) : Json(nullptr)},
                         {"tolerance", run.sc.time.energy_tolerance}};
  if (!run.sc.indenters.empty()) {
    j["metrics"]["peak_indenter_force_component"] = peak_indenter_;  // largest |component| over the rows
    for (const auto& f : run.sim.indenter_forces()) j["indenters"].push_back({{"final_force", {f.x, f.y, f.z}}});
  }
}

void Summary::timing(const Run& run, Json& t) {
  const Simulation& sim = run.sim;
  const PdBody& b = sim.body();
  t["wall_s"] = std::chrono::duration<double>(Clock::now() - run.started).count();  // everything but this file
  t["observers_s"] = t["wall_s"].get<double>() - run.loop_s - run.build_s;
  t["build_s"] = run.build_s;
  t["loop_s"] = run.loop_s;
  if (run.sc.time.stop_when_settled) t["settle_s"] = run.settle_s;  // the settle watch (time.stop_when)
  t["checkpoint_s"] = run.checkpoint_s;                             // writing checkpoints (part of observers_s)
  t["checkpoints_written"] = run.checkpoints.size();                // (by this process)
  t["threads"] = omp_get_max_threads();
  t["contact_list_builds"] = sim.contact().rebuilds();
  t["contact_list_scans"] = sim.contact().displacement_scans();
  t["contact_mover_checks"] = sim.contact().mover_checks();
  const auto& ph = sim.phase_times();  // the parts of loop_s (plus the time-step choice)
  t["phases_s"] = {{"bonds", ph.bonds},
                   {"short_range_contact", ph.short_range_contact},
                   {"indenters", ph.indenters},
                   {"spheres", ph.spheres},
                   {"integrate", ph.integrate}};
  // how the bond kernel shares out its work (0: the row kernels)
  t["bond_chunks"] = b.tiles.built ? b.tiles.chunk_offset.size() - 1 : 0;
  t["ns_per_bond_step"] = run.ns_per_bond_step();
}

}  // namespace

std::unique_ptr<Observer> make_summary_observer(const Observers& all) { return std::make_unique<Summary>(all); }

}  // namespace pdlee
