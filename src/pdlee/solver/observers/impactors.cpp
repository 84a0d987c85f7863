// impactors.csv and summary.json's `impactors`: the grains' observables (analysis/impactors.hpp),
// updated after every step; summary.json's `impacts`: the target's state after each impact
// (analysis/impact_records.hpp), for which it asks for a row at the step a grain first touches.
#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "pdlee/analysis/impact_records.hpp"
#include "pdlee/analysis/impactors.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class Impactors : public Observer {
 public:
  void start(Run& run) override {
    log_.emplace(run.sim, run.dir);
    records_.emplace(run.sim);
  }
  // (before the row, so that a record taken at it sees the grains' state of its own step)
  bool after_step(Run& run) override {
    if (run.sim.system().spheres.empty()) return false;
    log_->update(run.sim);
    return records_->after_step(run.sim);
  }
  void row(Run& run) override {
    if (!run.sim.system().spheres.empty()) records_->row(run.sampler.last_row(), *log_);
  }
  void finish(Run& run) override {
    if (run.sim.system().spheres.empty()) return;
    records_->finish(run.sampler.last_row(), *log_);
    run.files.push_back({"impactors", run.dir + "/impactors.csv", ""});
    const auto& tracks = log_->tracks();
    for (size_t k = 0; k < tracks.size(); ++k) {
      const auto rb = ImpactorLog::rebound(tracks[k]);
      auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-"); };
      run.notes.push_back(rb.status == "rebounded"
                              ? fmt::format("impactor {}: rebounded, e_n = {}, e_t = {}, speed ratio {}", k,
                                            num(rb.e_n), num(rb.e_t), num(rb.speed_ratio))
                              : fmt::format("impactor {}: {} (not rebounded: no restitution)", k, rb.status));
    }
  }
  void state(Run& run, StateArchive& a) override {
    a.tag("impactors");
    if (a.reading()) {
      log_.emplace(run.sim, "");  // (the file is reopened by its state)
      records_.emplace(run.sim);
    }
    log_->state(a, run.dir);
    records_->state(a);
  }
  void summarize(const Run& run, nlohmann::ordered_json& j) const override {
    if (run.sim.system().spheres.empty()) return;
    j["impactors"] = log_->summary(run.sim);
    j["impacts"] = impacts_json(records_->records(), run.columns);
    j["outputs"]["impactors"] = "impactors.csv";
  }

 private:
  std::optional<ImpactorLog> log_;
  std::optional<ImpactRecords> records_;
};

}  // namespace

std::unique_ptr<Observer> make_impactor_observer() { return std::make_unique<Impactors>(); }

}  // namespace pdlee
