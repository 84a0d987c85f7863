// impactors.csv and summary.json's `impactors`: the grains' observables (analysis/impactors.hpp),
// updated after every step.
#include <optional>

#include "pdlee/analysis/impactors.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class Impactors : public Observer {
 public:
  void start(Run& run) override { log_.emplace(run.sim, run.dir); }
  void step(Run& run) override { log_->update(run.sim); }
  void finish(Run& run) override {
    if (!run.sim.system().spheres.empty()) run.files.push_back({"impactors", run.dir + "/impactors.csv", ""});
  }
  void summarize(const Run& run, nlohmann::ordered_json& j) const override {
    if (run.sim.system().spheres.empty()) return;
    j["impactors"] = log_->summary(run.sim);
    j["outputs"]["impactors"] = "impactors.csv";
  }

 private:
  std::optional<ImpactorLog> log_;
};

}  // namespace

std::unique_ptr<Observer> make_impactor_observer() { return std::make_unique<Impactors>(); }

}  // namespace pdlee
