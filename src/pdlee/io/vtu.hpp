#pragma once
// ParaView output: binary (raw appended) VTU snapshots and a .pvd collection.
#include <string>
#include <vector>

#include "pdlee/analysis/metrics.hpp"

namespace pdlee {

// Writes atomically (temporary file + rename), so a file on disk is always complete.
void write_vtu(const std::string& path, const Simulation& sim, const Fields& f);

class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& relative_file);  // rewrites the .pvd each time
 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace pdlee
