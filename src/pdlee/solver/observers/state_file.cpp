// --state FILE: the final binary state (displacements, velocities, bond states), for bit-for-bit
// comparisons of two builds (tools/identical_outputs.py).
#include <fstream>

#include "pdlee/core/error.hpp"
#include "pdlee/pd/kernels.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

void write_state(const std::string& path, const PdBody& b) {
  std::ofstream o(path, std::ios::binary);
  if (!o) throw IoError("cannot write " + path);
  auto put = [&](const auto& vec) {
    o.write(reinterpret_cast<const char*>(vec.data()), static_cast<std::streamsize>(vec.size() * sizeof(vec[0])));
  };
  for (int d = 0; d < 3; ++d) put(b.u[d]);
  for (int d = 0; d < 3; ++d) put(b.v[d]);
  put(b.bond_code);
  put(plastic_set(b));  // (empty without the plastic law's set)
}

class StateFile : public Observer {
 public:
  void finish(Run& run) override {
    if (run.opt.state_file.empty()) return;
    write_state(run.opt.state_file, run.sim.body());
    run.files.push_back({"state", run.opt.state_file, ""});
  }
};

}  // namespace

std::unique_ptr<Observer> make_state_file_observer() { return std::make_unique<StateFile>(); }

}  // namespace pdlee
