#include "pdlee/solver/observers/columns.hpp"

#include <fmt/format.h>

#include <cmath>

namespace pdlee {

namespace {

using F = ColumnFormat;
using S = InSummary;
using Fam = ColumnFamily;
constexpr Fam kOne = Fam::One;

// New columns go at the end (a family's at the end of its family): the existing ones keep their
// place in timeseries.csv, which scripts read by position as well as by name. (Data, not a
// function: a metric is one more row.)
const std::vector<ColumnSpec> kColumns = {
    {"time", "s", F::Real10, S::Final, "metrics", kOne, [](const Sample& s, size_t) { return s.time; },
     "simulated time"},
    {"step", "-", F::Count, S::No, "metrics", kOne, [](const Sample& s, size_t) { return double(s.step); },
     "steps taken (summary: `derived.steps_run`)"},
    {"dt", "s", F::Real6, S::No, "metrics", kOne, [](const Sample& s, size_t) { return s.dt; },
     "length of the last step (summary: `derived.dt_initial`, `dt_min`, `dt_max`, `dt_last`)"},
    {"kinetic_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.kinetic; }, "kinetic energy of the particles and the grains"},
    {"bond_energy", "J", F::Real10, S::Final, "energy", kOne, [](const Sample& s, size_t) { return s.energy.bond; },
     "elastic energy of the intact bonds"},
    {"contact_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.contact; },
     "elastic energy of the contacts (short-range repulsion, grain contacts)"},
    {"released_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.released; }, "energy the broken bonds held when they broke"},
    {"plastic_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.plastic; }, "work of the plastic compression law"},
    {"external_work", "J", F::Real10, S::Final, "energy", kOne, [](const Sample& s, size_t) { return s.external_work; },
     "work of the driven boundaries and indenters"},
    {"total_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.total() - s.external_work; },
     "sum of the energies less `external_work`: constant but for rounding and the time step's error"},
    {"broken_bonds", "-", F::Count, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return double(s.broken_bonds); },
     "broken directed bonds (each bond counted from both ends)"},
    {"damaged_particles", "-", F::Count, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return double(s.damaged_particles); }, "particles with damage > 0"},
    {"removed_particles", "-", F::Count, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return double(s.removed_particles); },
     "particles with damage > `metrics.damage_threshold`"},
    {"mass_removed", "kg", F::Real10, S::Final, "metrics", kOne, [](const Sample& s, size_t) { return s.mass_removed; },
     "mass of the removed particles (the paper's mass loss, section 5)"},
    {"mean_displacement", "m", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.mean_displacement; },
     "mean displacement magnitude over all particles (clamped ones too; see `mean_displacement_free`)"},
    {"max_force_per_particle", "N", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.max_force; },
     "largest magnitude of the net force on any particle at this step (summary: at the end of the run; the "
     "run's peak is `peak_force_per_particle`)"},
    {"max_von_mises_per_particle", "Pa", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.max_von_mises; },
     "largest von Mises stress of any particle (bond-virial stress) at this step (summary: at the end of the "
     "run; the run's peak is `peak_von_mises_per_particle`)"},
    {"indenter_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.indenter; }, "potential energy of the indenters"},
    {"indenter_fx", "N", F::Real10, S::No, "metrics", kOne, [](const Sample& s, size_t) { return s.indenter_force.x; },
     "force of the body on all indenters, x"},
    {"indenter_fy", "N", F::Real10, S::No, "metrics", kOne, [](const Sample& s, size_t) { return s.indenter_force.y; },
     "the same, y"},
    {"indenter_fz", "N", F::Real10, S::No, "metrics", kOne, [](const Sample& s, size_t) { return s.indenter_force.z; },
     "the same, z"},
    {"dissipated_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.dissipated; }, "damping and friction losses of the grain contacts"},
    {"absorbed_energy", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.energy.absorbed; },
     "kinetic energy taken out by the absorbing boundaries (target.boundary[].type: absorbing)"},
    {"max_contact_force_per_particle", "N", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.max_contact_force; },
     "largest force of one grain on one particle at this step (Eq. 13; summary: at the end of the run)"},
    {"peak_force_per_particle", "N", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.peak_force; },
     "largest `max_force_per_particle` of any step so far (every step, not only the rows)"},
    {"peak_von_mises_per_particle", "Pa", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.peak_von_mises; },
     "largest `max_von_mises_per_particle` of any step so far (every step: summed by the bond kernel)"},
    {"peak_contact_force_per_particle", "N", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.peak_contact_force; },
     "largest `max_contact_force_per_particle` of any step so far (every step)"},
    {"mean_displacement_free", "m", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.mean_displacement_free; },
     "mean displacement magnitude over the particles neither clamped nor driven (`target.boundary`)"},
    {"mean_displacement_free_average", "m", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.mean_displacement_free_average; },
     "time average of `mean_displacement_free` over the steps in the last `metrics.average_window` of "
     "`time.end` so far (0 before; summary: over the whole window)"},
    {"detached_mass", "kg", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.detached_mass; },
     "mass (`metrics.mass`) of the fragments no longer bonded to the body (docs/model.md)"},
    {"detached_particles", "-", F::Count, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return double(s.detached_particles); }, "particles of those fragments"},
    {"crater_depth", "m", F::Real10, S::Final, "metrics", kOne, [](const Sample& s, size_t) { return s.crater_depth; },
     "depth below the undeformed impact surface of the removed particles joined to it (docs/model.md)"},
    {"erosion_ratio", "-", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.erosion_ratio; },
     "`mass_removed` over the grains' total mass (`impactors`; 0 without): section 3.2's erosion rate (Fig. 6), "
     "target mass lost per erodent mass"},
    {"mean_displacement_attached", "m", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.mean_displacement_attached; },
     "mean displacement magnitude over the attached particles: neither clamped nor driven nor in a detached "
     "fragment (`detached_particles`) nor removed (damage above `metrics.damage_threshold`); the debris does "
     "not count (docs/model.md)"},
    {"kinetic_energy_attached", "J", F::Real10, S::Final, "energy", kOne,
     [](const Sample& s, size_t) { return s.kinetic_energy_attached; },
     "kinetic energy of those particles (`time.settle.kinetic_fraction` compares it with its largest row)"},
    {"mean_displacement_free_projected", "m", F::Real10, S::Final, "metrics", kOne,
     [](const Sample& s, size_t) { return s.mean_displacement_free_projected; },
     "`mean_displacement_free` as it would be at `time.end` if every detached fragment in flight (no net "
     "force on it, a spacing or more from its place and moving on away) flew on at its centre-of-mass "
     "velocity and the rest stayed as it is (equal to it at `time.end`; for a run stopped when settled, "
     "docs/studies-settling.md)"},
    {"broken_bonds_{}", "-", F::Count, S::Final, "metrics", Fam::PerInterface,
     [](const Sample& s, size_t k) { return double(s.interface_broken[k]); },
     "broken directed bonds joining the interface's two materials"},
    {"delaminated_area_{}", "m^2", F::Real10, S::Final, "metrics", Fam::PerInterface,
     [](const Sample& s, size_t k) { return s.interface_area[k]; },
     "`broken_bonds_<interface>` / (2 n_A), n_A the bonds crossing a unit area of a lattice plane (docs/model.md)"},
    {"damage_layer_{}", "-", F::Real10, S::Final, "metrics", Fam::PerLayer,
     [](const Sample& s, size_t k) { return s.layer_damage[k]; }, "mean damage (Eq. 7) of the layer's particles"},
};

// summary.json impactors[], one row per key in the order written.
using J = nlohmann::ordered_json;
using IR = ImpactorLog::Row;
J vec(Vec3 v) { return {v.x, v.y, v.z}; }
J num(double v) { return std::isfinite(v) ? J(v) : J(nullptr); }  // NaN: not defined (null)
J aimed_only(const IR& r, Vec3 v) { return r.spec.aimed ? vec(v) : J(J::value_t::discarded); }
double kinetic_energy(const Sphere& s, Vec3 v, Vec3 w) {
  return 0.5 * s.mass * dot(v, v) + 0.5 * s.inertia * dot(w, w);
}

const std::vector<ImpactorKeySpec> kImpactorKeys = {
    {"diameter", "m", [](const IR& r) { return J(2 * r.sphere.radius); }, "grain diameter"},
    {"mass", "kg", [](const IR& r) { return J(r.sphere.mass); }, "grain mass"},
    {"initial_velocity", "m/s", [](const IR& r) { return vec(r.track.v0); }, "velocity at t = 0"},
    {"aim_point", "m", [](const IR& r) { return aimed_only(r, r.spec.aim_point); },
     "aimed grains: the surface point aimed at"},
    {"predicted_first_contact", "m", [](const IR& r) { return aimed_only(r, r.predicted_contact); },
     "aimed grains: the first touch on the particles' envelope"},
    {"peak_contact_force", "N", [](const IR& r) { return J(r.track.peak_force); },
     "largest magnitude of the total contact force"},
    {"contact_duration", "s", [](const IR& r) { return J(r.track.contact_time); }, "time in contact, all episodes"},
    {"first_contact_time", "s", [](const IR& r) { return r.track.t_first < 0 ? J(nullptr) : J(r.track.t_first); },
     "time of the first contact (null: none)"},
    {"contact_episodes", "-", [](const IR& r) { return J(r.track.contacts); }, "separate contact episodes"},
    {"max_penetration", "m", [](const IR& r) { return J(r.track.max_penetration); },
     "deepest penetration of the first episode (approach since first contact plus the first overlap, Fig. 4)"},
    {"max_overlap", "m", [](const IR& r) { return J(r.track.max_overlap); }, "deepest pair overlap"},
    {"rebound_velocity", "m/s", [](const IR& r) { return vec(r.sphere.v); }, "velocity at the end of the run"},
    {"rebound_speed", "m/s", [](const IR& r) { return J(norm(r.sphere.v)); }, "its magnitude"},
    {"rebound_status", "-", [](const IR& r) { return J(r.rebound.status); },
     "`rebounded` (free after its last contact and leaving the surface), `in_contact` (at the end of the run: "
     "not rebounded), `moving_in` (free but still approaching), `no_contact`; the three ratios below are null "
     "unless `rebounded`"},
    {"restitution_normal", "-", [](const IR& r) { return num(r.rebound.e_n); },
     "emergent normal restitution e_n = -v_n,out / v_n,in: v_in before the first contact, v_out after the last, "
     "along `rebound_normal`"},
    {"restitution_tangential", "-", [](const IR& r) { return num(r.rebound.e_t); },
     "v_t,out / v_t,in: the tangential velocity after, along the incoming one's direction (negative: reversed); "
     "null for a shot along the normal"},
    {"speed_ratio", "-", [](const IR& r) { return num(r.rebound.speed_ratio); },
     "speed after the last contact over the speed before the first"},
    {"restitution", "-", [](const IR& r) { return num(r.rebound.e_n); },
     "the same as `restitution_normal` (the key of earlier versions)"},
    {"rebound_normal", "-", [](const IR& r) { return vec(r.rebound.normal); },
     "outward normal e_n refers to: the aim normal when aimed, else the mean contact normal of the first "
     "episode (the direction of its normal impulse)"},
    {"final_spin", "rad/s", [](const IR& r) { return vec(r.sphere.omega); }, "angular velocity at the end"},
    {"work_on_target", "J", [](const IR& r) { return J(r.track.work_on_target); },
     "work of its contact forces on the PD particles"},
    {"kinetic_energy_lost", "J",
     [](const IR& r) {
       return J(kinetic_energy(r.sphere, r.track.v0, r.track.w0) -
                kinetic_energy(r.sphere, r.sphere.v, r.sphere.omega));
     },
     "translational and rotational kinetic energy at t = 0 less that at the end"},
};

// summary.json impacts[], the record's own keys in the order written (the state's columns follow).
using IRec = ImpactRecords::Record;
const std::vector<ImpactKeySpec> kImpactKeys = {
    {"impact", "-", [](const IRec&, size_t n) { return J(n); },
     "number of the impact, 1, 2, ... in the order of first contact"},
    {"impactor", "-", [](const IRec& r, size_t) { return J(r.impactor); }, "the grain's index in `impactors`"},
    {"first_contact_time", "s", [](const IRec& r, size_t) { return J(r.first_contact_time); },
     "end of the step in which the grain first touched a PD particle"},
    {"time", "s", [](const IRec& r, size_t) { return J(r.state.time); },
     "time of the record: the first contact of the next impact's grain, or the end of the run (`taken`)"},
    {"step", "-", [](const IRec& r, size_t) { return J(r.state.step); }, "its step (a row of timeseries.csv)"},
    {"taken", "-", [](const IRec& r, size_t) { return J(r.end_of_run ? "end_of_run" : "next_impact"); },
     "`next_impact`: at the end of the step in which the next impact's grain first touched the target (its "
     "force has not yet moved a particle: the state just before that impact); `end_of_run`: the last row"},
    {"rebound_status", "-", [](const IRec& r, size_t) { return J(r.rebound.status); },
     "the grain's `rebound_status` (`impactors[]`) at the record: `rebounded` unless it is still in contact "
     "(`in_contact`) or free but approaching (`moving_in`) as the next grain arrives"},
    {"restitution_normal", "-", [](const IRec& r, size_t) { return num(r.rebound.e_n); },
     "the grain's `restitution_normal` at the record (null unless `rebounded`)"},
    {"peak_contact_force", "N", [](const IRec& r, size_t) { return J(r.grain_peak_force); },
     "the grain's largest total contact force up to the record"},
};

// The per-particle maxima, which a record takes over its interval (its own rows and steps).
bool interval_maximum(const std::string& n) { return n.rfind("max_", 0) == 0 || n.rfind("peak_", 0) == 0; }

}  // namespace

const std::vector<ColumnSpec>& column_specs() { return kColumns; }
const std::vector<ImpactorKeySpec>& impactor_keys() { return kImpactorKeys; }
const std::vector<ImpactKeySpec>& impact_keys() { return kImpactKeys; }

// The state a record keeps: the summary's metrics but the time (a key of its own) and the time
// average over metrics.average_window, a window of the run (time.end), not of the impact.
bool in_impact_record(const ColumnSpec& c) {
  const std::string n = c.name;
  return c.summary != S::No && std::string(c.section) == "metrics" && n != "time" &&
         n != "mean_displacement_free_average";
}

nlohmann::ordered_json impacts_json(const std::vector<ImpactRecords::Record>& records,
                                    const std::vector<Column>& columns) {
  J arr = J::array();
  for (size_t k = 0; k < records.size(); ++k) {
    J q;
    for (const auto& key : kImpactKeys) q[key.name] = key.get(records[k], k + 1);
    for (const auto& c : columns)
      if (in_impact_record(*c.spec)) q[c.name] = c.json(c.value(records[k].state));
    arr.push_back(std::move(q));
  }
  return arr;
}

std::string Column::text(double v) const {
  switch (spec->format) {
    case F::Count: return fmt::format("{}", static_cast<long long>(v));
    case F::Real6: return fmt::format("{:.6g}", v);
    case F::Real10: break;
  }
  return fmt::format("{:.10g}", v);
}

nlohmann::ordered_json Column::json(double v) const {
  if (spec->format == F::Count) return static_cast<uint64_t>(v);
  return v;
}

std::vector<Column> expand_columns(const BodyGroups& g) {
  std::vector<Column> out;
  for (const auto& c : column_specs()) {
    if (c.family == kOne) {
      out.push_back({c.name, &c, 0});
      continue;
    }
    const auto& members = c.family == Fam::PerInterface ? g.interface_names : g.layer_names;
    for (size_t k = 0; k < members.size(); ++k) out.push_back({fmt::format(fmt::runtime(c.name), members[k]), &c, k});
  }
  return out;
}

std::string columns_markdown() {
  std::string s =
      "# Outputs: the time-series columns\n\n"
      "Generated by `pdlee columns` from the column table in `src/pdlee/solver/observers/columns.cpp`; "
      "`tests/cli/test_schema_doc.py` checks that this page is current.\n\n"
      "Each row of `timeseries.csv` holds these columns, in this order. A row is written every 1/100 of "
      "`time.end` (at most every 5 steps), every 20 steps while a grain is in contact, at the last step, "
      "or every `output.timeseries_interval` steps when that is set. The third column says which value "
      "`summary.json` keeps under the same name: the last row's, or the largest of all rows.\n\n"
      "`<interface>` stands for each pair of different materials that some bond joins, "
      "`<a>_<b>` in the order of `materials` (`gelcoat_csm`); `<layer>` for each name in `target.layers`. "
      "These families come after the other columns.\n\n"
      "| column | unit | summary.json | description |\n|---|---|---|---|\n";
  for (const auto& c : column_specs()) {
    std::string name = c.name;
    if (const auto p = name.find("{}"); p != std::string::npos)
      name.replace(p, 2, c.family == Fam::PerInterface ? "<interface>" : "<layer>");
    const std::string where = c.summary == S::No ? ""
                                                 : fmt::format("`{}.{}` ({})", c.section, name,
                                                               c.summary == S::Final ? "last row" : "largest row");
    s += fmt::format("| `{}` | {} | {} | {} |\n", name, c.unit, where, c.description);
  }
  s += "\n## summary.json `impactors[]`\n\nOne object per grain (`impactors`), these keys in this order.\n\n"
       "| key | unit | description |\n|---|---|---|\n";
  for (const auto& k : kImpactorKeys) s += fmt::format("| `{}` | {} | {} |\n", k.name, k.unit, k.description);
  s += "\n## summary.json `impacts[]`\n\nThe target's state after each impact (section 5.5, Figs. 28-29): one object "
       "per grain that touched the target (a PD particle), in the order of first contact; a grain touching it "
       "again, or only other grains, starts no new impact. \"After impact k\" is the state at the end of the step "
       "in which the grain of impact k + 1 first touches the target (velocity Verlet moves the particles and "
       "breaks bonds before that grain's first force acts, so the state is the one just before impact k + 1), "
       "or at the end of the run for the last; the run takes a time-series row at that step, so the record is "
       "that row. These keys in this order:\n\n"
       "| key | unit | description |\n|---|---|---|\n";
  for (const auto& k : kImpactKeys) s += fmt::format("| `{}` | {} | {} |\n", k.name, k.unit, k.description);
  s += "\nthen every column above that `summary.json` `metrics` has, under its name and as the row has it, but "
       "`time` (above) and `mean_displacement_free_average` (a window of the run, not of the impact):";
  std::string maxima, state;
  for (const auto& c : column_specs()) {
    if (!in_impact_record(c)) continue;
    std::string name = c.name;
    if (const auto p = name.find("{}"); p != std::string::npos)
      name.replace(p, 2, c.family == Fam::PerInterface ? "<interface>" : "<layer>");
    std::string& list = interval_maximum(name) ? maxima : state;
    list += fmt::format("{}`{}`", list.empty() ? "" : ", ", name);
  }
  s += " " + state + ". The per-particle maxima " + maxima +
       " are instead the largest since the previous record (from the start for the first): `max_*` of "
       "the rows in between and the record's own, `peak_*` of every step in between as well "
       "(`metrics.peaks: every_step`; the rows' with `rows`). A run with one grain has one record, at the end of "
       "the run: the summary's `metrics`, but that its `max_*` are the largest row's, not the last row's.\n";
  return s;
}

}  // namespace pdlee
