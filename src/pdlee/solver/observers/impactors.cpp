// impactors.csv and summary.json's `impactors`: the grains' observables (analysis/impactors.hpp),
// updated after every step.
#include <fmt/format.h>

#include <cmath>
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
    if (run.sim.system().spheres.empty()) return;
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
