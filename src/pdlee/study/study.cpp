#include "pdlee/study/study.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "pdlee/core/units.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/io/vtu.hpp"

extern char** environ;

namespace pdlee {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// ---------------------------------------------------------------- reading the study file

struct StudyReader {
  std::string file;
  SourceLocation at(const YAML::Node& n) const {
    SourceLocation s{file};
    if (n && n.Mark().line >= 0) {
      s.line = n.Mark().line + 1;
      s.column = n.Mark().column + 1;
    }
    return s;
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    throw InputError(at(n), key, msg);
  }
  // The keys a map may have; anything else is a typo worth naming.
  void only(const YAML::Node& m, const std::string& path, std::initializer_list<const char*> keys) const {
    if (!m.IsMap()) fail(m, path, "expected a map");
    for (auto it = m.begin(); it != m.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      bool known = false;
      std::string list;
      for (const char* a : keys) {
        known = known || k == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!known) fail(it->first, path + "." + k, fmt::format("unknown key '{}' (known: {})", k, list));
    }
  }
  std::string scalar(const YAML::Node& m, const std::string& k, const std::string& path, bool required,
                     const std::string& fallback = "") const {
    const YAML::Node n = m[k];
    if (!n || n.IsNull()) {
      if (required) fail(m, path + "." + k, "required key is missing");
      return fallback;
    }
    if (!n.IsScalar()) fail(n, path + "." + k, "expected a single value");
    return n.Scalar();
  }
};

// A value as `--set` takes it: a scalar as written, anything else as flow YAML.
std::string value_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e.SetSeqFormat(YAML::Flow);
  e.SetMapFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

// A file given in the study is relative to the study's folder; `--set include=` reads it relative to
// the working folder, so it is passed on as an absolute path.
std::string absolute_from(const std::string& dir, const std::string& p) {
  const fs::path q(p);
  return (q.is_absolute() ? q : fs::path(dir) / q).lexically_normal().string();
}

Override make_override(const StudyReader& r, const YAML::Node& where, const std::string& key, YAML::Node value,
                       const std::string& dir) {
  if (key == "include") {
    if (value.IsScalar()) value = YAML::Node(absolute_from(dir, value.Scalar()));
    if (value.IsSequence()) {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (const auto& v : value) seq.push_back(v.IsScalar() ? absolute_from(dir, v.Scalar()) : v.Scalar());
      value = seq;
    }
  }
  try {
    return parse_override(key + "=" + value_text(value));
  } catch (const InputError& e) {
    r.fail(where, key, fmt::format("not a key `pdlee run --set` takes: {}", e.what()));
  }
}

std::string sanitized(const std::string& s) {
  std::string o;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
    if (ok)
      o += c;
    else if (!o.empty() && o.back() != '_')
      o += '_';
  }
  while (!o.empty() && o.back() == '_') o.pop_back();
  return o.empty() ? "value" : o;
}

std::optional<double> quantity_of(const std::string& text) {
  std::string why;
  if (auto q = parse_quantity(text, &why)) return q->value;
  return std::nullopt;
}

std::vector<Override> overrides_of_map(const StudyReader& r, const YAML::Node& m, const std::string& path,
                                       const std::string& dir, std::vector<SourceLocation>& where) {
  if (!m.IsMap()) r.fail(m, path, "expected a map of key: value overrides");
  std::vector<Override> o;
  for (auto it = m.begin(); it != m.end(); ++it) {
    o.push_back(make_override(r, it->first, it->first.as<std::string>(), it->second, dir));
    where.push_back(r.at(it->first));
  }
  return o;
}

StudyAxis read_axis(const StudyReader& r, const YAML::Node& a, const std::string& path, const std::string& dir) {
  r.only(a, path, {"name", "key", "keys", "values", "variants", "label", "unit"});
  StudyAxis ax;
  ax.where = r.at(a);
  ax.name = r.scalar(a, "name", path, true);
  if (sanitized(ax.name) != ax.name) r.fail(a["name"], path + ".name", "use letters, digits, '.', '-' and '_' only");
  ax.label = r.scalar(a, "label", path, false, ax.name);
  ax.unit = r.scalar(a, "unit", path, false);
  if (!ax.unit.empty()) {
    std::string why;
    const auto u = parse_unit(ax.unit, &why);
    if (!u) r.fail(a["unit"], path + ".unit", fmt::format("unknown unit '{}': {}", ax.unit, why));
    ax.unit_factor = u->value;
  }
  const bool variants = a["variants"].IsDefined();
  if (variants == a["values"].IsDefined())
    r.fail(a, path, "give either `values` (with `key` or `keys`) or `variants` (named sets of overrides)");
  if (variants) {
    const YAML::Node v = a["variants"];
    if (!v.IsMap() || v.size() == 0) r.fail(v, path + ".variants", "expected a map name: {key: value, ...}");
    for (auto it = v.begin(); it != v.end(); ++it) {
      StudyValue sv;
      sv.label = it->first.as<std::string>();
      sv.text = sv.label;
      sv.overrides = overrides_of_map(r, it->second, path + ".variants." + sv.label, dir, sv.where);
      ax.values.push_back(sv);
    }
    return ax;
  }
  std::vector<std::string> keys;
  if (a["keys"].IsDefined()) {
    if (a["key"].IsDefined()) r.fail(a["keys"], path + ".keys", "give `key` or `keys`, not both");
    if (!a["keys"].IsSequence() || a["keys"].size() == 0) r.fail(a["keys"], path + ".keys", "expected a list of keys");
    for (const auto& k : a["keys"]) keys.push_back(k.as<std::string>());
  } else {
    keys.push_back(r.scalar(a, "key", path, true));
  }
  const YAML::Node vals = a["values"];
  if (!(vals.IsSequence() || vals.IsMap()) || vals.size() == 0)
    r.fail(vals, path + ".values", "expected a list of values or a map label: value");
  auto add = [&](const std::string& label, const YAML::Node& v, const YAML::Node& where) {
    StudyValue sv;
    if (keys.size() == 1) {
      sv.overrides.push_back(make_override(r, where, keys[0], v, dir));
      sv.where.push_back(r.at(where));
      sv.text = value_text(v);
    } else {
      if (!v.IsSequence() || v.size() != keys.size())
        r.fail(where, path + ".values",
               fmt::format("with {} keys each value is a list of {}", keys.size(), keys.size()));
      for (size_t k = 0; k < keys.size(); ++k) {
        sv.overrides.push_back(make_override(r, where, keys[k], v[k], dir));
        sv.where.push_back(r.at(where));
      }
      sv.text = value_text(v[0]);
    }
    if (v.IsScalar() || keys.size() > 1) sv.numeric = quantity_of(sv.text);
    if (sv.numeric) sv.display = *sv.numeric / ax.unit_factor;
    // a quantity on an axis with a unit is labelled by its number in that unit: speed=30
    sv.label = !label.empty()                   ? label
               : sv.display && !ax.unit.empty() ? sanitized(fmt::format("{:g}", *sv.display))
                                                : sanitized(value_text(keys.size() == 1 ? v : v[0]));
    ax.values.push_back(sv);
  };
  if (vals.IsMap())
    for (auto it = vals.begin(); it != vals.end(); ++it) add(it->first.as<std::string>(), it->second, it->first);
  else
    for (const auto& v : vals) add("", v, v);
  std::set<std::string> seen;
  for (const auto& v : ax.values)
    if (!seen.insert(v.label).second)
      r.fail(vals, path + ".values",
             fmt::format("two values are labelled '{}': name them (a map label: value)", v.label));
  return ax;
}

double unit_factor(const StudyReader& r, const YAML::Node& n, const std::string& path, const std::string& unit) {
  if (unit.empty()) return 1;
  std::string why;
  const auto u = parse_unit(unit, &why);
  if (!u) r.fail(n, path, fmt::format("unknown unit '{}': {}", unit, why));
  return u->value;
}

// ---------------------------------------------------------------- running

std::atomic<int> g_study_signal{0};
extern "C" void pdlee_study_on_signal(int sig) { g_study_signal.store(sig); }

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("pdlee") : p.string();
}

std::string tools_dir() {
  if (const char* e = std::getenv("PDLEE_TOOLS_DIR")) return e;
#ifdef PDLEE_TOOLS_DIR
  return PDLEE_TOOLS_DIR;
#else
  return "tools";
#endif
}

std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::optional<json> read_json(const std::string& p) {
  std::ifstream f(p);
  if (!f) return std::nullopt;
  try {
    return json::parse(f);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The time of the last complete row of a case's time series (its progress), or -1.
double last_row_time(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return -1;
  const std::streamoff size = f.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  f.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto end = tail.find_last_of('\n');
  if (end == std::string::npos) return -1;
  const auto begin = tail.find_last_of('\n', end == 0 ? 0 : end - 1);
  const std::string line = tail.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin + 1));
  try {
    return std::stod(line);
  } catch (...) {
    return -1;
  }
}

std::string duration_text(double s) {
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

struct CaseState {
  const StudyCase* c = nullptr;
  std::string dir, status = "pending";
  double end_time = 0, wall_s = 0;
  std::string resolved;                      // the scenario as it would run (resolved YAML)
  bool done_before = false, reused = false;  // reused: copied from another study's identical run
  bool resumable = false;  // an interrupted run of this scenario with a checkpoint: continued, not restarted
};

std::string fmt_num(double v) { return fmt::format("{:.10g}", v); }

std::string csv_cell(const json& v) {
  if (v.is_number()) return fmt_num(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") != std::string::npos) {
      std::string q = "\"";
      for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      return q + "\"";
    }
    return s;
  }
  return "";
}

// One flat record of what a case produced: summary.json's numeric metrics, then the first grain's
// rebound and force, then its time and size.
json case_record(const json& sum) {
  json r;
  if (sum.contains("metrics"))
    for (const auto& [k, v] : sum["metrics"].items())
      if (v.is_number()) r[k] = v;
  if (sum.contains("impactors") && sum["impactors"].is_array() && !sum["impactors"].empty()) {
    const json& g = sum["impactors"][0];
    for (const char* k : {"restitution_normal", "restitution_tangential", "speed_ratio", "peak_contact_force",
                          "contact_duration", "rebound_speed", "work_on_target", "mass"})
      if (g.contains(k) && (g[k].is_number() || g[k].is_null()))
        r[std::string(k == std::string("mass") ? "grain_mass" : k)] = g[k];
  }
  // how the case ended: at time.end, or settled (time.stop_when) and when
  if (sum.contains("stop_reason") && sum["stop_reason"].is_string()) r["stop_reason"] = sum["stop_reason"];
  if (sum.contains("stop_time") && sum["stop_time"].is_number()) r["stop_time"] = sum["stop_time"];
  if (sum.contains("particles")) r["particles"] = sum["particles"];
  if (sum.contains("derived") && sum["derived"].contains("steps_run")) r["steps"] = sum["derived"]["steps_run"];
  return r;
}

void write_table(const std::string& path, const std::vector<std::string>& head,
                 const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t i = 0; i < head.size(); ++i) out += (i ? "," : "") + head[i];
  out += "\n";
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + row[i];
    out += "\n";
  }
  write_text_atomic(path, out);
}

class StudyRunner {
 public:
  StudyRunner(const StudySpec& s, const StudyOptions& o, std::vector<StudyCase> cases)
      : s_(s), o_(o), cases_(std::move(cases)) {}

  int run();

 private:
  void prepare();
  static bool holds_run_of(const std::string& dir, const std::string& resolved, double* wall_s);
  static bool holds_scenario(const std::string& dir, const std::string& resolved);
  void reuse(CaseState& cs);
  void share_cores(int cores);
  void write_outputs();
  void write_manifest();
  pid_t spawn(CaseState& cs, int threads);
  void finished(CaseState& cs, int wstatus);
  void progress_line();
  int report();

  const StudySpec& s_;
  const StudyOptions& o_;
  std::vector<StudyCase> cases_;
  std::vector<CaseState> st_;
  std::string out_;
  std::map<pid_t, size_t> running_;
  std::vector<std::string> elsewhere_;  // other studies' case folders beside this one (for reuse)
  bool scanned_ = false;
  std::map<pid_t, std::chrono::steady_clock::time_point> started_;
  std::map<pid_t, int> threads_;  // the threads each running case was given
  int ran_ = 0;
  double ran_wall_ = 0;
};

void StudyRunner::prepare() {
  out_ = o_.output_dir;
  fs::create_directories(out_ + "/cases");
  // one study at a time in a folder: two would run the same cases and mix their files
  const std::string lock = out_ + "/.study.lock";
  const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0 || flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw IoError(fmt::format("{}: another pdlee study is running in this folder (or it cannot be locked)", out_));
  st_.resize(cases_.size());
  for (size_t i = 0; i < cases_.size(); ++i) {
    CaseState& cs = st_[i];
    cs.c = &cases_[i];
    cs.dir = "cases/" + cases_[i].name;
    const Scenario sc = load_scenario(s_.scenario, cases_[i].overrides);
    cs.end_time = sc.time.end;
    cs.resolved = sc.resolved_yaml;
    // Done: it completed, and with this very scenario (its resolved.yaml holds the same resolved
    // input: a changed study, scenario or parameter set runs the case again).
    const std::string d = out_ + "/" + cs.dir;
    double wall = 0;
    if (holds_run_of(d, cs.resolved, &wall)) {
      cs.status = "completed";
      cs.done_before = true;
      cs.wall_s = wall;
      const auto rec = read_json(d + "/study_case.json");
      cs.reused = rec && rec->contains("reused_from");  // (copied by an earlier run of the study)
    } else if (holds_scenario(d, cs.resolved) && !checkpoint_files(d).empty()) {
      cs.resumable = true;  // (a damaged checkpoint makes the case fail with the reason; rerun it with no folder)
    } else if (o_.reuse) {
      reuse(cs);
    }
  }
}

// A folder's resolved.yaml (after the header line) is this scenario, every default filled in.
bool StudyRunner::holds_scenario(const std::string& d, const std::string& resolved) {
  // (a cheap text comparison that rules out nearly every folder looked at)
  const std::string res = read_file(d + "/resolved.yaml");
  const auto nl = res.find('\n');
  // (after the scenario comes what the run derived from it: the `derived:` section)
  if (nl == std::string::npos || res.compare(nl + 1, resolved.size(), resolved) != 0) return false;
  const size_t at = res.find_first_not_of('\n', nl + 1 + resolved.size());
  return at == std::string::npos || res.compare(at, 8, "derived:") == 0;
}

// A folder holds a completed run of this scenario: its summary says completed and its resolved.yaml
// (after the header line) is the scenario, every default filled in.
bool StudyRunner::holds_run_of(const std::string& d, const std::string& resolved, double* wall_s) {
  if (!holds_scenario(d, resolved)) return false;  // (the scenario first: it rules out nearly every folder)
  const auto sum = read_json(d + "/summary.json");
  if (!sum || sum->value("status", "") != "completed") return false;
  if (wall_s && sum->contains("timing")) *wall_s = (*sum)["timing"].value("wall_s", 0.0);
  return true;
}

// The same scenario may have run in another study beside this one (section 5.4.3's apex cases are
// section 5.4's across cases): the run is copied, not repeated. The match is on the whole resolved
// scenario, so only a bit-identical run is taken (the thread count does not change the result).
void StudyRunner::reuse(CaseState& cs) {
  std::error_code ec;
  const fs::path here = fs::weakly_canonical(out_, ec);
  if (!scanned_) {
    scanned_ = true;
    for (const auto& study : fs::directory_iterator(here.parent_path(), ec)) {
      if (!study.is_directory() || fs::equivalent(study.path(), here, ec)) continue;
      std::error_code ec2;
      for (const auto& c : fs::directory_iterator(study.path() / "cases", ec2))
        if (c.is_directory() && fs::exists(c.path() / "resolved.yaml")) elsewhere_.push_back(c.path().string());
    }
    std::sort(elsewhere_.begin(), elsewhere_.end());
  }
  for (const auto& src : elsewhere_) {
    double wall = 0;
    if (!holds_run_of(src, cs.resolved, &wall)) continue;
    const std::string d = out_ + "/" + cs.dir;
    fs::remove_all(d, ec);
    fs::copy(src, d, fs::copy_options::recursive, ec);
    if (ec || !holds_run_of(d, cs.resolved, nullptr)) {
      fs::remove_all(d, ec);  // a half copy is not a result: the case runs
      return;
    }
    json rec = read_json(d + "/study_case.json").value_or(json::object());
    rec["reused_from"] = fs::relative(src, here, ec).string();
    write_text_atomic(d + "/study_case.json", rec.dump(2) + "\n");
    cs.status = "completed";
    cs.done_before = true;
    cs.reused = true;
    cs.wall_s = wall;
    if (!o_.quiet) fmt::print("{}: the same run as {}, copied\n", cs.c->name, rec["reused_from"].get<std::string>());
    return;
  }
}

pid_t StudyRunner::spawn(CaseState& cs, int threads) {
  const std::string d = out_ + "/" + cs.dir;
  std::error_code ec;
  if (!cs.resumable) fs::remove_all(d, ec);  // never a mix of two runs' files
  fs::create_directories(d);
  // (an interrupted case continues from its checkpoint: `pdlee run` checks it is of this scenario)
  std::vector<std::string> args{self_exe(),   "run",  s_.scenario, cs.resumable ? "--resume" : "-o", d,
                                "--progress", "none", "--threads", std::to_string(threads)};
  if (!o_.images) args.push_back("--no-images");
  json rec;
  rec["study"] = s_.file;
  rec["scenario"] = s_.scenario;
  rec["overrides"] = json::array();
  for (const auto& ov : cs.c->overrides) {
    args.push_back("--set");
    args.push_back(ov.path + "=" + ov.value);
    rec["overrides"].push_back(ov.path + "=" + ov.value);
  }
  std::string cmd;
  for (const auto& a : args)
    cmd += (cmd.empty() ? "" : " ") + (a.find_first_of(" []{}*") == std::string::npos ? a : "'" + a + "'");
  rec["command"] = cmd;
  if (cs.resumable) {
    rec["resumed"] = true;
    if (!o_.quiet) fmt::print("{}: resuming its interrupted run from its checkpoint\n", cs.c->name);
  }
  write_text_atomic(d + "/study_case.json", rec.dump(2) + "\n");

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = d + "/run.log";
  // (a resumed case's log goes on after the interrupted run's)
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | (cs.resumable ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);  // Ctrl-C reaches the study, which tells the case once
  posix_spawnattr_setpgroup(&at, 0);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, &at, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  if (rc != 0) throw IoError(fmt::format("cannot start {}: {}", argv[0], std::strerror(rc)));
  cs.status = "running";
  return pid;
}

void StudyRunner::finished(CaseState& cs, int wstatus) {
  const std::string d = out_ + "/" + cs.dir;
  const auto sum = read_json(d + "/summary.json");
  const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  cs.status = sum ? sum->value("status", "failed") : "failed";
  if (code == kExitInterrupted) cs.status = "interrupted";
  if (code != 0 && cs.status == "completed") cs.status = "failed";
  if (o_.quiet) return;
  ++ran_;
  ran_wall_ += cs.wall_s;
  size_t done = 0;
  for (const auto& c : st_) done += c.status == "completed";
  std::string what;
  if (cs.status == "completed" && sum && sum->contains("metrics")) {
    const json& m = (*sum)["metrics"];
    if (m.contains("mass_removed"))
      what = fmt::format(": {} damaged, {:.4g} mg removed", m.value("damaged_particles", 0L),
                         m.value("mass_removed", 0.0) * 1e6);
  } else if (cs.status != "completed") {
    what = fmt::format(" (exit {}; see {}/run.log)", code, d);
  }
  const size_t left = st_.size() - done;
  std::string eta;
  if (cs.status == "completed" && left > 0 && ran_ > 0) {
    size_t pending = 0;
    for (const auto& c : st_) pending += c.status == "pending" || c.status == "running";
    if (pending > 0)
      eta = fmt::format("; about {} left", duration_text(ran_wall_ / ran_ * static_cast<double>(pending) /
                                                         std::max<size_t>(1, std::min<size_t>(o_.jobs, pending))));
  }
  fmt::print("[{}/{}] {} {} in {}{}{}\n", done, st_.size(), cs.c->name, cs.status, duration_text(cs.wall_s), what, eta);
  std::fflush(stdout);
}

void StudyRunner::progress_line() {
  std::string line;
  for (const auto& [pid, i] : running_) {
    const CaseState& cs = st_[i];
    const double t = last_row_time(out_ + "/" + cs.dir + "/timeseries.csv");
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_[pid]).count();
    line += fmt::format("{}{} {}", line.empty() ? "" : ", ", cs.c->name,
                        t >= 0 && cs.end_time > 0 ? fmt::format("{:.0f}%", 100 * t / cs.end_time) : "starting");
    line += fmt::format(" ({})", duration_text(el));
  }
  if (!line.empty()) fmt::print("  running: {}\n", line);
  std::fflush(stdout);
}

void StudyRunner::write_manifest() {
  json m;
  m["name"] = s_.name;
  m["description"] = s_.description;
  m["study_file"] = s_.file;
  m["scenario"] = s_.scenario;
  m["scale"] = o_.scale;
  m["axes"] = json::array();
  for (size_t ai = 0; ai < s_.axes.size(); ++ai) {
    const StudyAxis& a = s_.axes[ai];
    json ja{{"name", a.name}, {"label", a.label}, {"unit", a.unit}, {"unit_factor", a.unit_factor}};
    ja["values"] = json::array();
    for (size_t vi = 0; vi < a.values.size(); ++vi) {
      const StudyValue& v = a.values[vi];
      bool used = false;  // (--only: the values of the cases run, so that the plots have no empty panels)
      for (const auto& cs : st_) used = used || cs.c->index[ai] == vi;
      if (used)
        ja["values"].push_back({{"label", v.label},
                                {"text", v.text},
                                {"numeric", v.numeric ? json(*v.numeric) : json(nullptr)},
                                {"display", v.display ? json(*v.display) : json(nullptr)}});
    }
    m["axes"].push_back(ja);
  }
  m["plot"] = {{"x", s_.plot_x},
               {"series", s_.plot_series},
               {"panels", s_.plot_panels.empty() ? json(nullptr) : json(s_.plot_panels)}};
  m["figures"] = json::array();
  for (const auto& f : s_.figures)
    m["figures"].push_back({{"y", f.y},
                            {"unit", f.unit},
                            {"unit_factor", f.unit_factor},
                            {"label", f.label},
                            {"paper", f.paper},
                            {"trend", f.trend.empty() ? json(nullptr) : json(f.trend)}});
  m["pictures"] = s_.pictures;
  m["cases"] = json::array();
  for (const auto& cs : st_) {
    json jc{{"name", cs.c->name}, {"dir", cs.dir}};
    json ax = json::object(), num = json::object(), disp = json::object();
    for (size_t a = 0; a < s_.axes.size(); ++a) {
      const StudyValue& v = s_.axes[a].values[cs.c->index[a]];
      ax[s_.axes[a].name] = v.label;
      num[s_.axes[a].name] = v.numeric ? json(*v.numeric) : json(nullptr);
      disp[s_.axes[a].name] = v.display ? json(*v.display) : json(nullptr);
    }
    jc["axes"] = ax;
    jc["numeric"] = num;
    jc["display"] = disp;
    jc["status"] = cs.status == "running" ? "pending" : cs.status;
    jc["wall_seconds"] = cs.wall_s;
    if (cs.reused) jc["reused"] = true;
    m["cases"].push_back(jc);
  }
  write_text_atomic(out_ + "/study.json", m.dump(2) + "\n");
}

void StudyRunner::write_outputs() {
  write_manifest();
  std::vector<std::string> metric_cols, impact_cols;
  std::vector<json> records(st_.size());
  std::vector<std::vector<json>> impacts(st_.size());
  auto add_cols = [](std::vector<std::string>& cols, const json& r) {
    for (const auto& [k, v] : r.items())
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  };
  for (size_t i = 0; i < st_.size(); ++i) {
    if (st_[i].status != "completed") continue;
    const auto sum = read_json(out_ + "/" + st_[i].dir + "/summary.json");
    if (!sum) continue;
    records[i] = case_record(*sum);
    add_cols(metric_cols, records[i]);
    if (sum->contains("impacts") && (*sum)["impacts"].is_array())
      for (const auto& rec : (*sum)["impacts"]) {
        json flat;
        for (const auto& [k, v] : rec.items())
          if (v.is_number() || v.is_null() || v.is_string()) flat[k] = v;
        add_cols(impact_cols, flat);
        impacts[i].push_back(flat);
      }
  }
  std::vector<std::string> head{"case"};
  for (const auto& a : s_.axes) head.push_back(a.name);
  std::vector<std::string> head_cases = head;
  head_cases.insert(head_cases.end(), {"status", "wall_seconds"});
  head_cases.insert(head_cases.end(), metric_cols.begin(), metric_cols.end());
  std::vector<std::vector<std::string>> rows, irows;
  for (size_t i = 0; i < st_.size(); ++i) {
    std::vector<std::string> pre{st_[i].c->name};
    for (size_t a = 0; a < s_.axes.size(); ++a) pre.push_back(csv_cell(s_.axes[a].values[st_[i].c->index[a]].label));
    std::vector<std::string> row = pre;
    row.push_back(st_[i].status == "running" ? "pending" : st_[i].status);
    row.push_back(st_[i].status == "completed" ? fmt::format("{:.1f}", st_[i].wall_s) : "");
    for (const auto& k : metric_cols) row.push_back(records[i].contains(k) ? csv_cell(records[i][k]) : "");
    rows.push_back(row);
    for (const auto& rec : impacts[i]) {
      std::vector<std::string> ir = pre;
      for (const auto& k : impact_cols) ir.push_back(rec.contains(k) ? csv_cell(rec[k]) : "");
      irows.push_back(ir);
    }
  }
  write_table(out_ + "/study.csv", head_cases, rows);
  if (!impact_cols.empty()) {
    std::vector<std::string> ih = head;
    ih.insert(ih.end(), impact_cols.begin(), impact_cols.end());
    write_table(out_ + "/impacts.csv", ih, irows);
  }
}

int StudyRunner::report() {
  const std::string tool = tools_dir() + "/study_report.py";
  if (!fs::exists(tool)) {
    fmt::print(stderr, "pdlee study: {} not found (set PDLEE_TOOLS_DIR); study.csv is written\n", tool);
    return 0;
  }
  // Debian's python3 (with python3-matplotlib) rather than another one earlier on the PATH
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = fmt::format("{} '{}' '{}'{}", py, tool, out_, o_.quiet ? " > /dev/null" : "");
  const int rc = std::system(cmd.c_str());
  const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
  if (code == 127)
    fmt::print(stderr,
               "pdlee study: python3 is missing, so there are no plots; install it with `sudo apt install "
               "python3-matplotlib` (or scripts/install-deps). study.csv is written.\n");
  else if (code == 3)
    fmt::print(stderr,
               "pdlee study: matplotlib is missing, so there are no plots; install it with `sudo apt install "
               "python3-matplotlib` (or scripts/install-deps). study.csv and report.md are written.\n");
  else if (code != 0)
    fmt::print(stderr, "pdlee study: the report tool failed (exit {}); study.csv is written\n", code);
  return code;
}

// Nothing is left to start: the cores of the finished cases go to those still running (the last
// case of a study would otherwise run on one core while the others idle). A case takes the new count
// at its next step (SIGUSR1, its .threads file); its results do not depend on it.
void StudyRunner::share_cores(int cores) {
  const int n = static_cast<int>(running_.size());
  int k = 0;
  for (auto& [pid, i] : running_) {
    const int want = cores / n + (k++ < cores % n ? 1 : 0);
    if (want <= threads_[pid]) continue;
    write_text_atomic(out_ + "/" + st_[i].dir + "/.threads", fmt::format("{}\n", want));
    kill(pid, SIGUSR1);
    threads_[pid] = want;
  }
}

int StudyRunner::run() {
  prepare();
  size_t before = 0;
  for (const auto& c : st_) before += c.done_before;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = std::max(1, std::min<int>(o_.jobs, static_cast<int>(st_.size() - before)));
  const int threads = o_.threads > 0 ? o_.threads : std::max(1, cores / jobs);
  if (!o_.quiet) {
    fmt::print("study {}: {} in {}", s_.name, counted(static_cast<long long>(st_.size()), "case"), out_);
    const auto reused = std::count_if(st_.begin(), st_.end(), [](const CaseState& c) { return c.reused; });
    if (before) fmt::print(", {} done before", before);
    if (reused) fmt::print(" ({} copied from the studies beside it)", reused);
    fmt::print("; {} at a time, {} each\n", jobs, counted(threads, "thread"));
    std::fflush(stdout);
  }
  write_outputs();
  std::signal(SIGINT, pdlee_study_on_signal);
  std::signal(SIGTERM, pdlee_study_on_signal);
  // The cases inherit SIGUSR1 ignored until they handle it (a case asked too early keeps running:
  // it reads its .threads at its first step).
  std::signal(SIGUSR1, SIG_IGN);
  size_t next = 0;
  bool told = false;
  auto last_progress = std::chrono::steady_clock::now();
  while (true) {
    const int sig = g_study_signal.load();
    if (sig && !told) {
      for (const auto& [pid, i] : running_) kill(pid, SIGINT);  // each case finishes its step and its files
      told = true;
      if (!o_.quiet) fmt::print("pdlee study: stopping; the running cases write their files\n");
    }
    while (!sig && static_cast<int>(running_.size()) < jobs && next < st_.size()) {
      CaseState& cs = st_[next];
      if (cs.status == "completed") {
        ++next;
        continue;
      }
      const pid_t pid = spawn(cs, threads);
      running_[pid] = next;
      started_[pid] = std::chrono::steady_clock::now();
      threads_[pid] = threads;
      ++next;
    }
    if (running_.empty()) break;
    if (!sig && o_.threads == 0 && next >= st_.size()) share_cores(cores);
    int wstatus = 0;
    const pid_t pid = waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0 && running_.count(pid)) {
      CaseState& cs = st_[running_[pid]];
      cs.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_[pid]).count();
      running_.erase(pid);
      threads_.erase(pid);
      finished(cs, wstatus);
      write_outputs();
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!o_.quiet && o_.progress_every_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_progress).count() > o_.progress_every_s) {
      progress_line();
      last_progress = std::chrono::steady_clock::now();
    }
  }
  write_outputs();
  size_t completed = 0, failed = 0;
  for (const auto& c : st_) {
    completed += c.status == "completed";
    failed += c.status == "failed" || c.status == "numerical_failure";
  }
  if (o_.report) report();
  if (!o_.quiet)
    fmt::print("study {}: {} of {} completed; {}/study.csv{}\n", s_.name, completed, st_.size(), out_,
               fs::exists(out_ + "/report.md") ? fmt::format(", {}/report.md", out_) : "");
  if (g_study_signal.load()) {
    fmt::print(stderr, "pdlee study: interrupted; run the same command again to finish the {} other cases\n",
               st_.size() - completed);
    return kExitInterrupted;
  }
  return failed ? kExitNumerical : kExitOk;
}

}  // namespace

StudySpec load_study(const std::string& path) {
  StudyReader r{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(SourceLocation{path}, "", "cannot open the study file");
  } catch (const YAML::ParserException& e) {
    throw InputError(SourceLocation{path, e.mark.line + 1, e.mark.column + 1}, "",
                     fmt::format("YAML syntax: {}", e.msg));
  }
  if (!root.IsMap() || !root["study"])
    throw InputError(SourceLocation{path, 1}, "study", "a study file has one map `study:`");
  r.only(root, "", {"study"});
  const YAML::Node st = root["study"];
  r.only(st, "study", {"name", "description", "scenario", "set", "axes", "plot", "figures", "pictures"});
  StudySpec s;
  s.file = fs::absolute(path).lexically_normal().string();
  s.dir = fs::path(s.file).parent_path().string();
  s.name = r.scalar(st, "name", "study", false, fs::path(path).stem().string());
  if (sanitized(s.name) != s.name) r.fail(st["name"], "study.name", "use letters, digits, '.', '-' and '_' only");
  s.description = r.scalar(st, "description", "study", false);
  s.scenario = absolute_from(s.dir, r.scalar(st, "scenario", "study", true));
  if (!fs::exists(s.scenario)) r.fail(st["scenario"], "study.scenario", fmt::format("no such file: {}", s.scenario));
  if (st["set"]) s.set = overrides_of_map(r, st["set"], "study.set", s.dir, s.set_where);
  const YAML::Node axes = st["axes"];
  if (!axes || !axes.IsSequence() || axes.size() == 0)
    r.fail(st, "study.axes", "expected a list of axes (at least one)");
  std::set<std::string> names;
  for (size_t i = 0; i < axes.size(); ++i) {
    s.axes.push_back(read_axis(r, axes[i], fmt::format("study.axes[{}]", i), s.dir));
    if (!names.insert(s.axes.back().name).second)
      r.fail(axes[i]["name"], fmt::format("study.axes[{}].name", i), "two axes have this name");
  }
  auto axis_named = [&](const YAML::Node& n, const std::string& p, const std::string& v) {
    if (!names.count(v) && v != "impact")
      r.fail(n, p, fmt::format("no axis named '{}' (axes: {})", v, fmt::join(names, ", ")));
  };
  s.plot_x = s.axes[0].name;
  if (const YAML::Node p = st["plot"]) {
    r.only(p, "study.plot", {"x", "series", "panels"});
    if (p["x"]) {
      s.plot_x = p["x"].as<std::string>();
      axis_named(p["x"], "study.plot.x", s.plot_x);
    }
    if (p["panels"]) {
      s.plot_panels = p["panels"].as<std::string>();
      axis_named(p["panels"], "study.plot.panels", s.plot_panels);
    }
    if (const YAML::Node se = p["series"]) {
      if (se.IsScalar())
        s.plot_series.push_back(se.Scalar());
      else
        for (const auto& v : se) s.plot_series.push_back(v.as<std::string>());
      for (const auto& v : s.plot_series) axis_named(se, "study.plot.series", v);
    }
  }
  if (const YAML::Node f = st["figures"]) {
    if (!f.IsSequence()) r.fail(f, "study.figures", "expected a list of {y: metric, unit, label, paper, trend}");
    for (size_t i = 0; i < f.size(); ++i) {
      const std::string p = fmt::format("study.figures[{}]", i);
      r.only(f[i], p, {"y", "unit", "label", "paper", "trend"});
      StudyFigure fg;
      fg.y = r.scalar(f[i], "y", p, true);
      fg.unit = r.scalar(f[i], "unit", p, false);
      fg.unit_factor = unit_factor(r, f[i]["unit"], p + ".unit", fg.unit);
      fg.label = r.scalar(f[i], "label", p, false, fg.y);
      fg.paper = r.scalar(f[i], "paper", p, false);
      fg.trend = r.scalar(f[i], "trend", p, false);
      if (!fg.trend.empty() && fg.trend != "increasing" && fg.trend != "decreasing")
        r.fail(f[i]["trend"], p + ".trend", "expected increasing or decreasing (the trend the paper states)");
      s.figures.push_back(fg);
    }
  }
  if (const YAML::Node pc = st["pictures"]) {
    s.pictures_where = r.at(pc);
    if (!pc.IsSequence()) r.fail(pc, "study.pictures", "expected a list of the scenario's image names");
    for (const auto& v : pc) s.pictures.push_back(v.as<std::string>());
  }
  return s;
}

std::vector<StudyCase> expand_study(const StudySpec& s, const StudyOptions& opt) {
  // --only: for each axis named, the labels kept
  std::vector<std::set<std::string>> keep(s.axes.size());
  for (const auto& o : opt.only) {
    SourceLocation w;
    w.origin = "--only";
    const auto eq = o.find('=');
    size_t a = 0;
    while (eq != std::string::npos && a < s.axes.size() && s.axes[a].name != o.substr(0, eq)) ++a;
    if (eq == std::string::npos || a == s.axes.size())
      throw InputError(w, o, "expected AXIS=LABEL[,LABEL...] with an axis of the study");
    std::stringstream labels(o.substr(eq + 1));
    for (std::string l; std::getline(labels, l, ',');) {
      bool known = false;
      for (const auto& v : s.axes[a].values) known = known || v.label == l;
      if (!known) {
        std::string all;
        for (const auto& v : s.axes[a].values) all += (all.empty() ? "" : ", ") + v.label;
        throw InputError(w, o, fmt::format("axis {} has no value '{}' (its values: {})", s.axes[a].name, l, all));
      }
      keep[a].insert(l);
    }
  }
  std::vector<StudyCase> cases;
  std::vector<size_t> idx(s.axes.size(), 0);
  while (true) {
    StudyCase c;
    c.index = idx;
    c.overrides = s.set;
    c.where = s.set_where;
    for (size_t a = 0; a < s.axes.size(); ++a) {
      const StudyValue& v = s.axes[a].values[idx[a]];
      c.name += (a ? "__" : "") + s.axes[a].name + "=" + v.label;
      c.overrides.insert(c.overrides.end(), v.overrides.begin(), v.overrides.end());
      c.where.insert(c.where.end(), v.where.begin(), v.where.end());
    }
    c.overrides.insert(c.overrides.end(), opt.extra.begin(), opt.extra.end());
    c.where.resize(c.overrides.size(), SourceLocation{"", 0, 0, "--set"});
    bool kept = true;
    for (size_t a = 0; a < s.axes.size(); ++a)
      kept = kept && (keep[a].empty() || keep[a].count(s.axes[a].values[idx[a]].label));
    if (kept) cases.push_back(std::move(c));
    size_t a = s.axes.size();
    while (a > 0 && ++idx[a - 1] == s.axes[a - 1].values.size()) idx[--a] = 0;
    if (a == 0) break;
  }
  for (auto& c : cases) {
    Scenario sc;
    try {
      sc = load_scenario(s.scenario, c.overrides);
      if (opt.scale != 1) {
        // --scale: a coarser (or finer) lattice over the same geometry; the horizon stays the same
        // number of spacings, so the bond family and the stencil are those of the full study.
        c.overrides.push_back({"target.spacing", fmt::format("{:.17g} m", sc.target.spacing * opt.scale)});
        c.overrides.push_back({"target.horizon", fmt::format("{:.17g} dx", sc.target.horizon / sc.target.spacing)});
        sc = load_scenario(s.scenario, c.overrides);
      }
    } catch (const InputError& e) {
      // a key the study sets: name the study file's line; otherwise the scenario's place, and the case
      for (size_t k = c.overrides.size(); k-- > 0;)
        if (e.where().origin.rfind("--set", 0) == 0 && c.overrides[k].path == e.key() && k < c.where.size() &&
            c.where[k].origin.empty())
          throw InputError(c.where[k], e.key(), fmt::format("{} (case {})", e.message(), c.name));
      throw InputError(e.where(), e.key(), fmt::format("{} (study {}, case {})", e.message(), s.file, c.name));
    }
    for (const auto& p : s.pictures) {
      bool found = false;
      std::string names;
      for (const auto& im : sc.output.images) {
        found = found || im.name == p;
        names += (names.empty() ? "" : ", ") + im.name;
      }
      if (!found)
        throw InputError(s.pictures_where, "study.pictures",
                         fmt::format("case {} draws no picture named '{}' (its images: {})", c.name, p,
                                     names.empty() ? "none" : names));
    }
  }
  return cases;
}

int run_study(const StudySpec& s, const StudyOptions& opt) {
  StudyOptions o = opt;
  if (o.output_dir.empty())
    o.output_dir = "results/studies/" + s.name + (o.scale != 1 ? fmt::format("_scale{:g}", o.scale) : "");
  std::vector<StudyCase> cases = expand_study(s, o);
  if (o.list_only) {
    for (const auto& c : cases) {
      fmt::print("{}\n", c.name);
      for (const auto& ov : c.overrides) fmt::print("    --set {}={}\n", ov.path, ov.value);
    }
    return 0;
  }
  StudyRunner r(s, o, std::move(cases));
  return r.run();
}

}  // namespace pdlee
