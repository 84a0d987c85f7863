#pragma once
// ParaView output: binary (raw appended) VTU snapshots and a .pvd collection.
#include <string>
#include <vector>

#include "pdlee/analysis/metrics.hpp"

namespace pdlee {

// The particles with the fields of output.fields (analysis/field_table.hpp), each with its unit and
// component names; the field data hold the material and layer names by index and the units.
// Written atomically (temporary file + rename), so a file on disk is always complete.
void write_vtu(const std::string& path, const Simulation& sim, const Fields& f);
// The DEM spheres (grains) as points: id, radius, mass, velocity, angular velocity, force, torque;
// a series of its own beside the particles' (ParaView: Glyph, sphere scaled by radius).
void write_grains_vtu(const std::string& path, const Simulation& sim);

class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& relative_file);  // rewrites the .pvd each time
  // Its entries, for checkpoints; reading them rewrites the .pvd (dropping what a killed run added since).
  void state(class StateArchive& a);
  [[nodiscard]] const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }

 private:
  void write() const;
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace pdlee
