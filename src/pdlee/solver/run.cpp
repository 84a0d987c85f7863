#include "pdlee/solver/run.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/analysis/impactors.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/core/version.hpp"
#include "pdlee/io/vtu.hpp"
#include "pdlee/render/render.hpp"
#include "pdlee/solver/simulation.hpp"

namespace fs = std::filesystem;

namespace pdlee {

std::atomic<bool> g_stop_requested{false};

extern "C" void pdlee_on_sigint(int) { g_stop_requested.store(true); }

void install_interrupt_handler() { std::signal(SIGINT, pdlee_on_sigint); }

namespace {

using Clock = std::chrono::steady_clock;

std::string num(double v) { return fmt::format("{:.10g}", v); }

void write_state(const std::string& path, const PdBody& b) {
  std::ofstream o(path, std::ios::binary);
  if (!o) throw IoError("cannot write " + path);
  auto put = [&](const auto& vec) {
    o.write(reinterpret_cast<const char*>(vec.data()), static_cast<std::streamsize>(vec.size() * sizeof(vec[0])));
  };
  for (int d = 0; d < 3; ++d) put(b.u[d]);
  for (int d = 0; d < 3; ++d) put(b.v[d]);
  put(b.bond_code);
  put(b.bond_plastic);
}

// Draws the pictures whose time has come: `due(image)` says which.
template <class Due>
void write_images(const Simulation& sim, const Fields& f, const std::string& dir, std::vector<std::string>& written, Due&& due) {
  const auto& sc = sim.scenario();
  const PdBody& b = sim.body();
  const FieldSource src = make_field_source(sim, f);
  for (const auto& im : sc.output.images) {
    if (!due(im)) continue;
    const FieldInfo& field = *find_field(im.field);  // (the loader checked the name)
    RenderRequest r;
    r.positions.resize(b.n);
    r.values.resize(b.n);
    for (size_t i = 0; i < b.n; ++i) {
      r.positions[i] = im.deformed ? b.position(i) : Vec3{b.X[0][i], b.X[1][i], b.X[2][i]};
      const double val = picture_value(field, src, i);
      // removed material (damage above the threshold) is drawn as a gap: NaN values are skipped
      r.values[i] = im.hide_removed && f.damage[i] > sc.damage_threshold ? std::numeric_limits<double>::quiet_NaN() : val;
      if (im.zoom_center) {
        const Vec3 X{b.X[0][i], b.X[1][i], b.X[2][i]};
        for (int d = 0; d < 3; ++d)
          if (std::abs(X[d] - (*im.zoom_center)[d]) > 0.5 * *im.zoom_size) r.values[i] = std::numeric_limits<double>::quiet_NaN();
      }
    }
    r.particle_diameter = b.spacing;
    if (im.show_impactors)
      for (const auto& s : sim.system().spheres) {
        bool in = true;  // in a zoomed picture, only the grains inside the window
        if (im.zoom_center)
          for (int d = 0; d < 3; ++d) in = in && std::abs(s.x[d] - (*im.zoom_center)[d]) < 0.5 * *im.zoom_size + s.radius;
        if (in) r.balls.push_back({s.x, s.radius});
      }
    r.view = im.view;
    r.section_point = im.section_point;
    r.section_normal = im.section_normal;
    r.vmin = im.min;
    r.vmax = im.max;
    if (field.range_max > field.range_min) {
      if (!r.vmin) r.vmin = field.range_min;
      if (!r.vmax) r.vmax = field.range_max;
    }
    if (!field.categories.empty()) {
      r.categories = field.categories == "material" ? b.material_names : b.layer_names;
      if (r.categories.empty()) r.categories = {sc.target.material};
      if (!r.vmin) r.vmin = 0.0;
      if (!r.vmax) r.vmax = std::max(1.0, double(r.categories.size() - 1));
    }
    r.width = im.width;
    r.height = im.height;
    r.label = picture_label(field);
    r.title = im.title.empty() ? fmt::format("{}: {} at t = {:.4g} s", sc.name, r.label, sim.system().time) : im.title;
    const std::string p = dir + "/images/" + im.name + ".png";
    render_png(r, p);
    written.push_back(p);
  }
}

class Progress {
 public:
  Progress(RunOptions::Progress mode, bool quiet, double t_end) : t_end_(t_end), start_(Clock::now()), last_(start_) {
    if (quiet) mode = RunOptions::Progress::None;
    if (mode == RunOptions::Progress::Auto) mode = isatty(STDERR_FILENO) ? RunOptions::Progress::Bar : RunOptions::Progress::Lines;
    mode_ = mode;
  }
  // Progress in simulated time: with spheres the step adapts, so the number of steps is not known.
  void update(long step, double t, bool force = false) {
    if (mode_ == RunOptions::Progress::None) return;
    auto now = Clock::now();
    double since = std::chrono::duration<double>(now - last_).count();
    double el = std::chrono::duration<double>(now - start_).count();
    if (!force && since < (mode_ == RunOptions::Progress::Bar ? 0.2 : 10.0)) return;
    last_ = now;
    double frac = t_end_ > 0 ? std::min(1.0, t / t_end_) : 1.0;
    double sps = el > 0 ? step / el : 0.0;
    double eta = frac > 0 ? el * (1 - frac) / frac : 0.0;
    if (mode_ == RunOptions::Progress::Bar) {
      int w = 30, fill = static_cast<int>(frac * w);
      fmt::print(stderr, "\r[{}{}] {:5.1f}%  t = {:.4g} s  step {}  {:.0f} steps/s  ETA {:.0f} s ", std::string(fill, '#'),
                 std::string(w - fill, '.'), 100 * frac, t, step, sps, eta);
      if (frac >= 1) fmt::print(stderr, "\n");
    } else {
      fmt::print(stderr, "progress: {:5.1f}%  t = {:.4g} s  step {}  {:.0f} steps/s  ETA {:.0f} s\n", 100 * frac, t, step, sps, eta);
    }
    std::fflush(stderr);
  }
  void finish_line() {
    if (mode_ == RunOptions::Progress::Bar) fmt::print(stderr, "\n");
  }

 private:
  RunOptions::Progress mode_;
  double t_end_;
  Clock::time_point start_, last_;
};

}  // namespace

std::string derived_yaml(const Scenario& sc, const PdBody& b, const TimeStepInfo& ts) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "derived" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "particles" << YAML::Value << b.n;
  e << YAML::Key << "bonds_directed" << YAML::Value << b.bonds();
  e << YAML::Key << "horizon" << YAML::Value << num(b.horizon);
  e << YAML::Key << "horizon_in_spacings" << YAML::Value << num(b.horizon / b.spacing);
  e << YAML::Key << "stencil_bonds" << YAML::Value << b.stencil.size();
  e << YAML::Key << "lattice_isotropic_ratio" << YAML::Value << num(b.sums.isotropic_ratio);
  e << YAML::Key << "lattice_uniaxial_ratio" << YAML::Value << num(b.sums.uniaxial_ratio);
  e << YAML::Key << "dt_stable" << YAML::Value << num(ts.stable);
  e << YAML::Key << "dt" << YAML::Value << num(ts.dt);
  e << YAML::Key << "dt_rule" << YAML::Value << ts.rule;
  e << YAML::Key << "steps" << YAML::Value << ts.steps;
  e << YAML::Key << "pairs" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : b.derived) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << d.name;
    e << YAML::Key << "micromodulus" << YAML::Value << num(d.micromodulus);
    e << YAML::Key << "critical_stretch" << YAML::Value << num(d.critical_stretch);
    if (std::isfinite(d.yield_stretch)) e << YAML::Key << "compressive_yield_stretch" << YAML::Value << num(d.yield_stretch);
    e << YAML::Key << "effective_youngs_modulus" << YAML::Value << num(d.effective_youngs_modulus);
    e << YAML::Key << "effective_fracture_energy" << YAML::Value << num(d.effective_fracture_energy);
    if (d.input_fracture_energy > 0) e << YAML::Key << "input_fracture_energy" << YAML::Value << num(d.input_fracture_energy);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  std::vector<size_t> per(b.nmat, 0);
  for (size_t i = 0; i < b.n; ++i) ++per[b.material[i]];
  e << YAML::Key << "particles_per_material" << YAML::Value << YAML::BeginMap;
  for (int m = 0; m < b.nmat; ++m) e << YAML::Key << sc.materials[m].name << YAML::Value << per[m];
  e << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  RunResult res;
  res.output_dir = opt.output_dir.empty() ? "results/" + sc.name : opt.output_dir;
  const std::string dir = res.output_dir;
  std::error_code ec;
  fs::create_directories(dir + "/snapshots", ec);
  fs::create_directories(dir + "/images", ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", dir, ec.message()));

  auto t_build = Clock::now();
  Simulation sim(sc);
  const PdBody& b = sim.body();
  const TimeStepInfo& ts = sim.time_step();
  const double build_s = std::chrono::duration<double>(Clock::now() - t_build).count();
  write_text_atomic(dir + "/resolved.yaml", "# Scenario as run by pdlee " + std::string(kVersion) +
                                               ": every default filled in, SI units.\n" + sc.resolved_yaml + "\n" +
                                               derived_yaml(sc, b, ts));
  if (!opt.quiet) {
    const bool adapts = !sim.system().spheres.empty() && !sc.time.step;
    fmt::print("pdlee: {} particles, {} directed bonds, {} {} dt = {:.4g} s ({}; stable {:.4g} s), {}\n", b.n, b.bonds(),
               sim.system().spheres.size(), sim.system().spheres.size() == 1 ? "sphere," : "spheres,", ts.dt, ts.rule, ts.stable,
               adapts ? fmt::format("step adapts (time.adaptive: {})", sc.time.contact_aware ? "contact_aware" : "paper")
                      : fmt::format("{} steps", ts.steps));
  }

  // Default: a row every 1/100 of the run time, but a sample (one pass over all bonds) at most
  // every 5 steps; output.timeseries_interval gives a fixed number of steps instead.
  const long ts_every = sc.output.timeseries_interval;
  const double row_time = sc.time.end / 100;
  const long snap_every = sc.output.interval;
  Fields fields;
  PvdCollection pvd(dir + "/run.pvd"), grains_pvd(dir + "/grains.pvd");
  int snap_count = 0;
  long snap_step = -1;  // step of the last snapshot written
  auto snapshot = [&]() {
    if (!sc.output.snapshots) return;
    // Once per step: a run interrupted on a snapshot step would otherwise write the final
    // snapshot again and list it twice in the .pvd.
    if (sim.system().step == snap_step) return;
    snap_step = sim.system().step;
    const std::string name = fmt::format("snapshots/step_{:08d}.vtu", sim.system().step);
    write_vtu(dir + "/" + name, sim, fields);
    pvd.add(sim.system().time, name);
    if (!sim.system().spheres.empty()) {  // the grains: a series of their own
      const std::string grains = fmt::format("snapshots/grains_step_{:08d}.vtu", sim.system().step);
      write_grains_vtu(dir + "/" + grains, sim);
      grains_pvd.add(sim.system().time, grains);
    }
    ++snap_count;
  };

  std::ofstream csv(dir + "/timeseries.csv");
  if (!csv) throw IoError("cannot write " + dir + "/timeseries.csv");
  csv << "time,step,dt,kinetic_energy,bond_energy,contact_energy,released_energy,plastic_energy,external_work,"
         "total_energy,broken_bonds,damaged_particles,removed_particles,mass_removed,mean_displacement,"
         "max_force_per_particle,max_von_mises_per_particle,indenter_energy,indenter_fx,indenter_fy,indenter_fz,dissipated_energy\n";
  double peak_force = 0, peak_stress = 0, peak_indenter = 0;
  Sample last;
  bool numerical_failure = false;
  auto record = [&](bool with_fields_only = false) {
    last = take_sample(sim, sc.damage_threshold, fields);
    if (with_fields_only) return;
    const auto& e = last.energy;
    peak_force = std::max(peak_force, last.max_force);
    peak_stress = std::max(peak_stress, last.max_von_mises);
    Vec3 fi;  // force of the body on all indenters
    for (const auto& f : sim.indenter_forces()) fi += f;
    for (int d = 0; d < 3; ++d) peak_indenter = std::max(peak_indenter, std::abs(fi[d]));
    csv << fmt::format("{:.10g},{},{:.6g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n",
                       last.time, last.step, last.dt, e.kinetic, e.bond, e.contact, e.released, e.plastic, last.external_work,
                       e.total() - last.external_work, last.broken_bonds, last.damaged_particles, last.removed_particles,
                       last.mass_removed, last.mean_displacement, last.max_force, last.max_von_mises, e.indenter, fi.x, fi.y, fi.z, e.dissipated);
    csv.flush();
    if (!std::isfinite(e.total())) numerical_failure = true;
  };
  record();
  snapshot();

  Progress prog(opt.progress, opt.quiet, sc.time.end);
  double loop_s = 0;
  res.status = "completed";
  ImpactorLog imp(sim, dir);
  const double t_end = sc.time.end;
  long last_row_step = 0;
  std::vector<std::string> images;
  std::vector<char> drawn(sc.output.images.size(), 0);  // pictures with `at` are drawn when it comes, the rest at the end
  auto due = [&](const ImageSpec& im, double upto) { return !drawn[&im - sc.output.images.data()] && im.at && *im.at <= upto; };
  double next_row_time = row_time;
  for (long s = 1;; ++s) {
    auto t0 = Clock::now();
    sim.step(t_end);
    loop_s += std::chrono::duration<double>(Clock::now() - t0).count();
    const double t = sim.system().time;
    imp.update(sim);
    const bool last_step = t >= t_end * (1 - 1e-12);
    const bool stop = g_stop_requested.load();
    // Rows every 1/100 of the run, and every 20 steps while a grain is in contact: the peaks of force
    // and stress per particle (metrics) happen then and last a few microseconds.
    const bool in_contact = !sim.system().spheres.empty() && sim.sphere_contact().active() > 0;
    const bool row = ts_every > 0 ? s % ts_every == 0
                                  : ((t >= next_row_time * (1 - 1e-12) && s - last_row_step >= 5) || (in_contact && s - last_row_step >= 20));
    if (row || last_step || stop) {
      record();
      last_row_step = s;
      while (next_row_time <= t * (1 + 1e-12)) next_row_time += row_time;
    }
    // pictures asked for at a time during the run: drawn at the first step that reaches it
    const double upto = t * (1 + 1e-12);
    if (opt.write_images && !last_step && std::any_of(sc.output.images.begin(), sc.output.images.end(), [&](const auto& im) { return due(im, upto); })) {
      if (last.step != s) record(true);
      write_images(sim, fields, dir, images, [&](const ImageSpec& im) {
        if (!due(im, upto)) return false;
        drawn[&im - sc.output.images.data()] = 1;
        return true;
      });
    }
    if ((snap_every > 0 && s % snap_every == 0 && !last_step) ) {
      if (last.step != s) record(true);
      snapshot();
    }
    prog.update(s, t, last_step);
    if (last_step && !stop) break;
    if (numerical_failure) { res.status = "numerical_failure"; break; }
    if (stop) { res.status = "interrupted"; prog.finish_line(); break; }
  }
  if (last.step != sim.system().step) record();
  if (!numerical_failure) snapshot();  // the final state (skipped if it holds NaN: the last good one stays)
  if (opt.write_images && !numerical_failure)
    write_images(sim, fields, dir, images, [&](const ImageSpec& im) { return !drawn[&im - sc.output.images.data()]; });
  if (!opt.state_file.empty()) write_state(opt.state_file, b);

  nlohmann::ordered_json j;
  j["pdlee_version"] = kVersion;
  j["scenario"] = sc.name;
  j["source"] = sc.source_file;
  j["status"] = res.status;
  j["particles"] = b.n;
  j["bonds"] = b.bonds();
  {
    std::vector<size_t> per(b.nmat, 0);
    for (size_t i = 0; i < b.n; ++i) ++per[b.material[i]];
    auto& pm = j["particles_per_material"];
    pm = nlohmann::ordered_json::object();
    for (int m = 0; m < b.nmat; ++m) pm[sc.materials[m].name] = per[m];
  }
  auto& d = j["derived"];
  d["spacing"] = b.spacing;
  d["horizon"] = b.horizon;
  d["lattice_isotropic_ratio"] = b.sums.isotropic_ratio;
  d["lattice_uniaxial_ratio"] = b.sums.uniaxial_ratio;
  d["dt_stable"] = ts.stable;
  d["dt"] = ts.dt;
  d["dt_rule"] = ts.rule;
  d["steps"] = ts.steps;
  d["steps_run"] = sim.system().step;
  for (const auto& p : b.derived) {
    nlohmann::ordered_json q;
    q["micromodulus"] = p.micromodulus;
    q["critical_stretch"] = std::isfinite(p.critical_stretch) ? nlohmann::ordered_json(p.critical_stretch) : nlohmann::ordered_json(nullptr);
    q["effective_youngs_modulus"] = p.effective_youngs_modulus;
    q["effective_fracture_energy"] = std::isfinite(p.effective_fracture_energy) ? nlohmann::ordered_json(p.effective_fracture_energy) : nlohmann::ordered_json(nullptr);
    if (std::isfinite(p.yield_stretch)) q["compressive_yield_stretch"] = p.yield_stretch;
    (p.a == p.b ? d["materials"] : d["interfaces"])[p.name] = q;
  }
  auto& m = j["metrics"];
  m["time"] = sim.system().time;
  m["damage_threshold"] = sc.damage_threshold;
  m["mass_loss"] = last.mass_removed;
  m["removed_particles"] = last.removed_particles;
  m["mean_displacement"] = last.mean_displacement;
  m["max_force_per_particle"] = peak_force;
  m["max_stress_per_particle"] = peak_stress;
  m["damaged_particles"] = last.damaged_particles;
  m["broken_bonds"] = last.broken_bonds;
  if (!sc.indenters.empty()) {
    m["peak_indenter_force_component"] = peak_indenter;  // largest |component| of the body's force on the indenters, sampled rows
    for (const auto& f : sim.indenter_forces()) j["indenters"].push_back({{"final_force", {f.x, f.y, f.z}}});
  }
  if (!sim.system().spheres.empty()) j["impactors"] = imp.summary(sim);
  auto& en = j["energy"];
  en["kinetic"] = last.energy.kinetic;
  en["bond"] = last.energy.bond;
  en["contact"] = last.energy.contact;
  en["released_by_broken_bonds"] = last.energy.released;
  en["plastic"] = last.energy.plastic;
  en["indenter"] = last.energy.indenter;
  en["dissipated_in_contacts"] = last.energy.dissipated;
  en["external_work"] = last.external_work;
  auto& t = j["timing"];
  t["wall_s"] = std::chrono::duration<double>(Clock::now() - t_build).count();  // everything but this file
  t["observers_s"] = t["wall_s"].get<double>() - loop_s - build_s;
  t["build_s"] = build_s;
  t["loop_s"] = loop_s;
  t["threads"] = omp_get_max_threads();
  t["contact_list_builds"] = sim.contact().rebuilds();
  t["contact_list_scans"] = sim.contact().displacement_scans();
  t["contact_mover_checks"] = sim.contact().mover_checks();
  const auto& ph = sim.phase_times();  // the parts of loop_s (plus the time-step choice)
  t["phases_s"] = {{"bonds", ph.bonds}, {"short_range_contact", ph.short_range_contact}, {"indenters", ph.indenters},
                   {"spheres", ph.spheres}, {"integrate", ph.integrate}};
  t["bond_chunks"] = b.tiles.built ? b.tiles.chunk_offset.size() - 1 : 0;  // how the bond kernel shares out its work (0: rows)
  const double bond_steps = double(b.bonds()) * double(std::max<long>(1, sim.system().step));
  t["ns_per_bond_step"] = b.bonds() ? loop_s * 1e9 / bond_steps : 0.0;
  j["outputs"]["timeseries"] = "timeseries.csv";
  j["outputs"]["snapshots"] = snap_count;
  for (auto& p : images) j["outputs"]["images"].push_back(fs::path(p).filename().string());
  write_text_atomic(dir + "/summary.json", j.dump(2) + "\n");

  if (!opt.quiet) {
    fmt::print("pdlee: {} at t = {:.4g} s after {} steps; {} broken bonds, {} damaged particles, mass loss {:.4g} kg\n",
               res.status, sim.system().time, sim.system().step, last.broken_bonds, last.damaged_particles, last.mass_removed);
    fmt::print("pdlee: loop {:.2f} s, {:.3g} ns per directed bond-step, {} thread(s)\n", loop_s, t["ns_per_bond_step"].get<double>(), omp_get_max_threads());
    fmt::print("pdlee: summary   {}/summary.json\n", dir);
    fmt::print("pdlee: series    {}/timeseries.csv\n", dir);
    if (snap_count) fmt::print("pdlee: ParaView  {}/run.pvd ({} snapshots)\n", dir, snap_count);
    if (snap_count && !sim.system().spheres.empty()) fmt::print("pdlee: ParaView  {}/grains.pvd (the grains)\n", dir);
    for (auto& p : images) fmt::print("pdlee: picture   {}\n", p);
  }
  res.exit_code = res.status == "completed" ? kExitOk : (res.status == "interrupted" ? kExitInterrupted : kExitNumerical);
  return res;
}

}  // namespace pdlee
