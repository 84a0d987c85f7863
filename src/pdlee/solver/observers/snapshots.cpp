// ParaView output: snapshots/step_NNNNNNNN.vtu at the start, every output.interval steps and at the
// end, listed in run.pvd; with DEM spheres the grains beside them, snapshots/grains_step_NNNNNNNN.vtu,
// a series of their own (grains.pvd).
#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <set>

#include "pdlee/io/vtu.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class Snapshots : public Observer {
 public:
  void start(Run& run) override { write(run); }
  void step(Run& run) override {
    const long every = run.sc.output.interval;
    if (every > 0 && run.step() % every == 0 && !run.last_step && !run.failed) write(run);
  }
  void finish(Run& run) override {
    if (!run.failed) write(run);  // the final state (skipped if it holds NaN: the last good one stays)
    if (count_)
      run.files.push_back({"ParaView", run.dir + "/run.pvd", fmt::format("({})", counted(count_, "snapshot"))});
    if (grains_) run.files.push_back({"ParaView", run.dir + "/grains.pvd", "(the grains)"});
  }
  void summarize(const Run&, nlohmann::ordered_json& j) const override { j["outputs"]["snapshots"] = count_; }
  void state(Run& run, StateArchive& a) override {
    a.tag("snapshots");
    uint8_t has_pvd = pvd_.has_value(), has_grains = grains_.has_value();
    a(step_, count_, has_pvd, has_grains);
    if (a.reading()) {
      if (has_pvd) pvd_.emplace(run.dir + "/run.pvd");
      if (has_grains) grains_.emplace(run.dir + "/grains.pvd");
    }
    if (has_pvd) pvd_->state(a);
    if (has_grains) grains_->state(a);
    if (a.reading()) remove_later_snapshots(run);
  }

 private:
  // Those an interrupted run wrote after its checkpoint (its final snapshot among them): every
  // snapshot file the restored series do not list (the resumed run writes its own).
  void remove_later_snapshots(const Run& run) const {
    std::set<std::string> listed;
    for (const auto* p : {&pvd_, &grains_})
      if (*p)
        for (const auto& e : (*p)->entries()) listed.insert(e.second);
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(run.dir + "/snapshots", ec)) {
      const std::string rel = "snapshots/" + e.path().filename().string();
      if (e.path().extension() == ".vtu" && !listed.count(rel)) std::filesystem::remove(e.path(), ec);
    }
  }
  void write(Run& run) {
    if (!run.sc.output.snapshots) return;
    // Once per step: a run interrupted on a snapshot step would otherwise write the final
    // snapshot again and list it twice in the .pvd.
    if (run.step() == step_) return;
    step_ = run.step();
    if (!pvd_) {
      run.subdir("snapshots");
      pvd_.emplace(run.dir + "/run.pvd");
    }
    const std::string name = fmt::format("snapshots/step_{:08d}.vtu", step_);
    write_vtu(run.dir + "/" + name, run.sim, run.sampler.fields());
    pvd_->add(run.sim.system().time, name);
    ++count_;
    if (!run.sim.system().spheres.empty()) {
      if (!grains_) grains_.emplace(run.dir + "/grains.pvd");
      const std::string grains = fmt::format("snapshots/grains_step_{:08d}.vtu", step_);
      write_grains_vtu(run.dir + "/" + grains, run.sim);
      grains_->add(run.sim.system().time, grains);
    }
  }
  std::optional<PvdCollection> pvd_, grains_;
  long step_ = -1;  // of the last snapshot written
  int count_ = 0;
};

}  // namespace

std::unique_ptr<Observer> make_snapshot_observer() { return std::make_unique<Snapshots>(); }

}  // namespace pdlee
