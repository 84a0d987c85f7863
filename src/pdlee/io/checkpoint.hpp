#pragma once
// Checkpoint files: DIR/checkpoint/step_NNNNNNNNNN.ckpt, the newest `keep` of them kept.
//
// A file is "PDLEECKP", the format version, a header (the pdlee version, step, time, the resolved
// scenario the run was started from, the payload's size) with its CRC-32, then the payload (the
// run's state, core/archive.hpp) with its CRC-32. It is written to a temporary file, flushed to
// disk (fsync) and renamed into place, so that a file under its final name is always complete: a
// run killed while writing one leaves the previous checkpoints as they were.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace pdlee {

struct CheckpointInfo {
  std::string path;
  long step = 0;
  double time = 0;
  std::string pdlee_version;
  std::string scenario;  // the resolved scenario text it was written for
};

// Writes the payload as DIR/checkpoint/step_<step>.ckpt and removes all but the newest `keep`;
// returns its path. Throws IoError.
std::string write_checkpoint(const std::string& dir, long step, double time, const std::string& scenario,
                             const std::string& payload, int keep);

struct LoadedCheckpoint {
  CheckpointInfo info;
  std::string payload;
  std::vector<std::string> skipped;  // newer files refused (damaged, truncated), each with the reason
};

// The checkpoint files of DIR, newest first (by the step in their name).
std::vector<std::string> checkpoint_files(const std::string& dir);
// The newest readable checkpoint of DIR whose checksums hold, falling back to older ones.
// Throws CheckpointError when none can be read (naming each file and why), or when the newest
// readable one was written for another scenario than `scenario` (naming the first line that differs).
LoadedCheckpoint read_checkpoint(const std::string& dir, const std::string& scenario);
// Reads one file (throws CheckpointError naming what is wrong).
LoadedCheckpoint read_checkpoint_file(const std::string& path);
// Removes DIR/checkpoint (a completed run needs none).
void remove_checkpoints(const std::string& dir);

// A file written row by row (timeseries.csv, impactors.csv) that a resumed run continues: a
// checkpoint records its length (durable_size: flushed and on disk); reopen_at cuts off what the
// interrupted run wrote after it and appends from there.
class ResumableFile {
 public:
  void create(const std::string& path);  // throws IoError
  std::ofstream& out() { return out_; }
  [[nodiscard]] bool is_open() const { return out_.is_open(); }
  uint64_t durable_size();
  // Throws CheckpointError when the file is missing or shorter than the checkpoint says.
  void reopen_at(const std::string& path, uint64_t size);

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace pdlee
