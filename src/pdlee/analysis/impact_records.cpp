#include "pdlee/analysis/impact_records.hpp"

#include <algorithm>

#include "pdlee/core/archive.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {

ImpactRecords::ImpactRecords(const Simulation& sim)
    : touched_(sim.system().spheres.size(), 0), every_step_(sim.scenario().peaks_every_step) {}

bool ImpactRecords::after_step(const Simulation& sim) {
  const auto& states = sim.sphere_contact().sphere_states();
  const size_t before = order_.size();
  for (size_t k = 0; k < touched_.size() && k < states.size(); ++k)  // (a few grains: the whole per-step cost)
    if (!touched_[k] && states[k].pd_contacts > 0) {
      touched_[k] = 1;
      order_.push_back(k);
      t_first_.push_back(sim.system().time);
    }
  if (every_step_) {
    const Simulation::StepPeaks& p = sim.step_peaks();
    peak_force_ = std::max(peak_force_, p.force);
    peak_von_mises_ = std::max(peak_von_mises_, p.von_mises);
    peak_contact_ = std::max(peak_contact_, p.contact_force);
  }
  // The impacts that began before this step's first contacts end now: with grains that touch first
  // in the same step, the earlier of them ends as the later begins (a record of one row).
  if (order_.size() > before) due_ = order_.size() - 1 - records_.size();
  return due_ > 0;
}

void ImpactRecords::row(const Sample& s, const ImpactorLog& log) {
  fold_row(s);
  for (; due_ > 0; --due_) take(s, log, false);
}

void ImpactRecords::fold_row(const Sample& s) {
  row_force_ = std::max(row_force_, s.max_force);
  row_von_mises_ = std::max(row_von_mises_, s.max_von_mises);
  row_contact_ = std::max(row_contact_, s.max_contact_force);
}

void ImpactRecords::finish(const Sample& last, const ImpactorLog& log) {
  if (records_.size() < order_.size()) take(last, log, true);
}

void ImpactRecords::take(const Sample& s, const ImpactorLog& log, bool end_of_run) {
  // The row belongs to the interval it closes (its state is not yet the next grain's doing); a
  // second record at the same row (grains that touched first in one step) is that row alone.
  fold_row(s);
  Record r;
  r.impactor = order_[records_.size()];
  r.first_contact_time = t_first_[records_.size()];
  r.end_of_run = end_of_run;
  r.state = s;
  r.state.max_force = row_force_;
  r.state.max_von_mises = row_von_mises_;
  r.state.max_contact_force = row_contact_;
  r.state.peak_force = std::max(peak_force_, row_force_);
  r.state.peak_von_mises = std::max(peak_von_mises_, row_von_mises_);
  r.state.peak_contact_force = std::max(peak_contact_, row_contact_);
  const ImpactorLog::Track& t = log.tracks()[r.impactor];
  r.rebound = ImpactorLog::rebound(t);
  r.grain_peak_force = t.peak_force;
  records_.push_back(std::move(r));
  row_force_ = row_von_mises_ = row_contact_ = 0;
  peak_force_ = peak_von_mises_ = peak_contact_ = 0;
}

// (found by the archive through argument-dependent lookup: in namespace pdlee, not an unnamed one)
static void state(StateArchive& a, ImpactorLog::Rebound& r) { a(r.status, r.normal, r.e_n, r.e_t, r.speed_ratio); }
static void state(StateArchive& a, ImpactRecords::Record& r) {
  a(r.impactor, r.first_contact_time, r.end_of_run, r.state, r.rebound, r.grain_peak_force);
}

void ImpactRecords::state(StateArchive& a) {
  a.tag("impact_records");
  a(touched_, order_, t_first_, due_, every_step_, row_force_, row_von_mises_, row_contact_, peak_force_);
  a(peak_von_mises_, peak_contact_, records_);
}

}  // namespace pdlee
