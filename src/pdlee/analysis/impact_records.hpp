#pragma once
// The target's state after each impact (section 5.5 of the seed paper, Figs. 28-29: mass loss and
// mean displacement against the number of impacts): one record per grain that touched the target,
// in the order of first contact, written to summary.json's `impacts`.
//
// "After impact k" is the state at the end of the step in which the grain of impact k + 1 first
// touches a PD particle, or the run's last step for the last impact. That is the state just before
// impact k + 1: velocity Verlet moves the particles (with the forces of the step before) and breaks
// bonds at those positions before the grain's first contact force acts, which enters only the
// second half kick, so that step's displacements, bonds, damage and mass removed are not yet the
// new grain's doing (its first force, at an overlap of at most one step's approach, is in that
// step's |f_i| only). The record is a row of the time series (the impacts observer asks for one at
// that step), so a record and that row are the same numbers.
#include <string>
#include <vector>

#include "pdlee/analysis/impactors.hpp"
#include "pdlee/analysis/metrics.hpp"

namespace pdlee {

class ImpactRecords {
 public:
  explicit ImpactRecords(const Simulation& sim);

  // After every step, before its row (if any): notes the grains that touched the target for the
  // first time and folds the step's per-particle peaks (metrics.peaks: every_step) into the open
  // record's. True when a record is due at this step: a grain touched first while an earlier
  // impact's record is open (then the step must have a row).
  bool after_step(const Simulation& sim);
  // At every row: folds its per-particle maxima into the open record and takes the due records.
  // (The first record's maxima are those from the start of the run.)
  void row(const Sample& s, const ImpactorLog& log);
  // After the last step (whose row was taken): the open record, at the end of the run.
  void finish(const Sample& last, const ImpactorLog& log);

  struct Record {
    size_t impactor = 0;            // index in impactors
    double first_contact_time = 0;  // end of the step in which it first touched a PD particle
    bool end_of_run = false;        // taken at the end of the run (else as the next impact began)
    Sample state;                   // the row taken, the per-particle maxima those since the last record
    ImpactorLog::Rebound rebound;   // the grain's own, as of the record
    double grain_peak_force = 0;    // the grain's largest total contact force so far
  };
  [[nodiscard]] const std::vector<Record>& records() const { return records_; }
  void state(class StateArchive& a);  // (checkpoints)

 private:
  void take(const Sample& s, const ImpactorLog& log, bool end_of_run);
  void fold_row(const Sample& s);

  std::vector<char> touched_;                                      // per grain: has touched the target
  std::vector<size_t> order_;                                      // the grains in the order of first contact
  std::vector<double> t_first_;                                    // their first-contact times
  size_t due_ = 0;                                                 // impacts whose record the next row takes
  bool every_step_ = false;                                        // metrics.peaks: every_step
  double row_force_ = 0, row_von_mises_ = 0, row_contact_ = 0;     // the largest rows since the last record
  double peak_force_ = 0, peak_von_mises_ = 0, peak_contact_ = 0;  // and of every step (and the rows)
  std::vector<Record> records_;
};

}  // namespace pdlee
