#include "pdlee/io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/error.hpp"
#include "pdlee/core/version.hpp"

namespace fs = std::filesystem;

namespace pdlee {

namespace {

constexpr char kMagic[8] = {'P', 'D', 'L', 'E', 'E', 'C', 'K', 'P'};
constexpr uint32_t kFormat = 1;  // raise when the payload's layout changes

uint32_t crc(std::string_view s) {
  uLong c = crc32(0L, Z_NULL, 0);
  // (zlib takes at most 4 GiB per call)
  for (size_t off = 0; off < s.size(); off += (1u << 30)) {
    const size_t n = std::min<size_t>(s.size() - off, 1u << 30);
    c = crc32(c, reinterpret_cast<const Bytef*>(s.data() + off), static_cast<uInt>(n));
  }
  return static_cast<uint32_t>(c);
}

std::string header_bytes(const CheckpointInfo& h, uint64_t payload_size) {
  std::string out;
  StateArchive a(&out);
  std::string version = h.pdlee_version, scenario = h.scenario;
  long step = h.step;
  double time = h.time;
  a(version, step, time, scenario, payload_size);
  return out;
}

void write_all(int fd, const char* p, size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw IoError(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
}

// PDLEE_FAULT=kill-in-checkpoint:K: SIGKILL halfway through the K-th checkpoint this process writes.
bool fault_now() {
  static int written = 0;
  ++written;
  const char* f = std::getenv("PDLEE_FAULT");
  if (!f) return false;
  const std::string s(f), key = "kill-in-checkpoint:";
  return s.rfind(key, 0) == 0 && std::atoi(s.c_str() + key.size()) == written;
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

long step_of(const fs::path& p) {
  static const std::regex re(R"(step_(\d+)\.ckpt)");
  std::smatch m;
  const std::string name = p.filename().string();
  return std::regex_match(name, m, re) ? std::stol(m[1]) : -1;
}

// The first line where two scenario texts differ, for the message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga) la = "(end)";
    if (!gb) lb = "(end)";
    if (la != lb) return fmt::format("line {} of the resolved scenario: checkpoint '{}', this run '{}'", line, la, lb);
  }
}

}  // namespace

std::string write_checkpoint(const std::string& dir, long step, double time, const std::string& scenario,
                             const std::string& payload, int keep) {
  const std::string cdir = dir + "/checkpoint";
  std::error_code ec;
  fs::create_directories(cdir, ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", cdir, ec.message()));
  const std::string path = fmt::format("{}/step_{:010d}.ckpt", cdir, step);
  const std::string tmp = fmt::format("{}/.step_{:010d}.ckpt.tmp", cdir, step);
  CheckpointInfo h{path, step, time, kVersion, scenario};
  const std::string head = header_bytes(h, payload.size());
  const uint32_t head_crc = crc(head), body_crc = crc(payload);
  const uint64_t head_size = head.size();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw IoError(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  try {
    write_all(fd, kMagic, sizeof kMagic, tmp);
    write_all(fd, reinterpret_cast<const char*>(&kFormat), sizeof kFormat, tmp);
    write_all(fd, reinterpret_cast<const char*>(&head_size), sizeof head_size, tmp);
    write_all(fd, head.data(), head.size(), tmp);
    write_all(fd, reinterpret_cast<const char*>(&head_crc), sizeof head_crc, tmp);
    if (fault_now()) {  // (the tests' kill during a write: half the payload on disk)
      write_all(fd, payload.data(), payload.size() / 2, tmp);
      ::fsync(fd);
      std::raise(SIGKILL);
    }
    write_all(fd, payload.data(), payload.size(), tmp);
    write_all(fd, reinterpret_cast<const char*>(&body_crc), sizeof body_crc, tmp);
    if (::fsync(fd) != 0) throw IoError(fmt::format("cannot flush {}: {}", tmp, std::strerror(errno)));
  } catch (...) {
    ::close(fd);
    fs::remove(tmp, ec);
    throw;
  }
  ::close(fd);
  fs::rename(tmp, path, ec);
  if (ec) throw IoError(fmt::format("cannot rename {} to {}: {}", tmp, path, ec.message()));
  fsync_dir(cdir);
  // the newest `keep` stay; older ones and temporary files of killed writes go
  const auto files = checkpoint_files(dir);
  for (size_t k = static_cast<size_t>(std::max(keep, 1)); k < files.size(); ++k) fs::remove(files[k], ec);
  for (const auto& e : fs::directory_iterator(cdir, ec))
    if (e.path().filename().string().starts_with(".step_") && e.path() != tmp) fs::remove(e.path(), ec);
  return path;
}

std::vector<std::string> checkpoint_files(const std::string& dir) {
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/checkpoint", ec)) {
    const long s = step_of(e.path());
    if (s >= 0 && e.is_regular_file()) found.emplace_back(s, e.path().string());
  }
  std::sort(found.rbegin(), found.rend());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

LoadedCheckpoint read_checkpoint_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("cannot open it");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t fixed = sizeof kMagic + sizeof(uint32_t) + sizeof(uint64_t);
  if (all.size() < fixed || std::memcmp(all.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a pdlee checkpoint (no PDLEECKP at its start)");
  uint32_t format = 0;
  uint64_t head_size = 0;
  std::memcpy(&format, all.data() + 8, 4);
  std::memcpy(&head_size, all.data() + 12, 8);
  if (format != kFormat)
    throw CheckpointError(
        fmt::format("format {} (this pdlee reads format {}): resume it with the pdlee that wrote it", format, kFormat));
  if (head_size > all.size() - fixed || all.size() - fixed - head_size < 4)
    throw CheckpointError(fmt::format("truncated ({} bytes): its header is incomplete", all.size()));
  const std::string_view head(all.data() + fixed, head_size);
  uint32_t head_crc = 0;
  std::memcpy(&head_crc, all.data() + fixed + head_size, 4);
  if (crc(head) != head_crc) throw CheckpointError("its header's checksum does not match (the file is damaged)");
  LoadedCheckpoint out;
  out.info.path = path;
  uint64_t payload_size = 0;
  StateArchive a(head);
  a(out.info.pdlee_version, out.info.step, out.info.time, out.info.scenario, payload_size);
  const size_t start = fixed + head_size + 4;
  if (all.size() - start < payload_size + 4)
    throw CheckpointError(fmt::format("truncated ({} of {} bytes): written by a run killed while writing it?",
                                      all.size(), start + payload_size + 4));
  if (all.size() - start > payload_size + 4)
    throw CheckpointError(fmt::format("{} bytes longer than its header says", all.size() - start - payload_size - 4));
  uint32_t body_crc = 0;
  std::memcpy(&body_crc, all.data() + start + payload_size, 4);
  out.payload.assign(all.data() + start, payload_size);
  if (crc(out.payload) != body_crc) throw CheckpointError("its checksum does not match (the file is damaged)");
  return out;
}

LoadedCheckpoint read_checkpoint(const std::string& dir, const std::string& scenario) {
  const auto files = checkpoint_files(dir);
  if (files.empty())
    throw CheckpointError(fmt::format("no checkpoint in {}/checkpoint (the run wrote none before it stopped)", dir));
  std::vector<std::string> skipped;
  for (const auto& f : files) {
    LoadedCheckpoint c;
    try {
      c = read_checkpoint_file(f);
    } catch (const CheckpointError& e) {
      skipped.push_back(fmt::format("{}: {}", f, e.what()));
      continue;
    }
    if (c.info.scenario != scenario)
      throw CheckpointError(
          fmt::format("{} was written for another scenario ({}); a checkpoint continues only the run it was written by",
                      f, first_difference(c.info.scenario, scenario)));
    c.skipped = std::move(skipped);
    return c;
  }
  std::string why;
  for (const auto& s : skipped) why += "\n  " + s;
  throw CheckpointError("no checkpoint in " + dir + "/checkpoint can be read:" + why);
}

void remove_checkpoints(const std::string& dir) {
  std::error_code ec;
  fs::remove_all(dir + "/checkpoint", ec);
}

void ResumableFile::create(const std::string& path) {
  path_ = path;
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError("cannot write " + path);
}

uint64_t ResumableFile::durable_size() {
  if (!out_.is_open()) return 0;
  out_.flush();
  if (!out_) throw IoError("cannot write " + path_);
  const auto size = static_cast<uint64_t>(out_.tellp());
  const int fd = ::open(path_.c_str(), O_RDONLY);  // (fsync through any descriptor flushes the file)
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  return size;
}

void ResumableFile::reopen_at(const std::string& path, uint64_t size) {
  path_ = path;
  std::error_code ec;
  const auto have = fs::file_size(path, ec);
  if (ec || have < size)
    throw CheckpointError(
        fmt::format("{} holds {} bytes, fewer than the {} the checkpoint wrote: the folder was "
                    "changed after the run stopped",
                    path, ec ? 0 : have, size));
  fs::resize_file(path, size, ec);
  if (ec) throw IoError(fmt::format("cannot truncate {}: {}", path, ec.message()));
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_) throw IoError("cannot write " + path);
}

}  // namespace pdlee
