#include "pdlee/solver/preflight.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "pdlee/geometry/shapes.hpp"
#include "pdlee/pd/body.hpp"
#include "pdlee/pd/constants.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {

namespace {

double memory_of(double particles, double bonds) {
  return kBaseBytes + kBytesPerParticle * particles + kBytesPerBond * bonds;
}

std::string bytes_text(double b) {
  if (b >= 1e9) return fmt::format("{:.1f} GB", b / 1e9);
  return fmt::format("{:.0f} MB", std::max(1.0, b / 1e6));
}

std::string duration_text(double s) {
  if (s < 120) return fmt::format("{:.0f} s", std::max(1.0, s));
  if (s < 7200) return fmt::format("{:.0f} min", s / 60);
  if (s < 3 * 86400) return fmt::format("{:.1f} h", s / 3600);
  if (s < 3 * 365 * 86400) return fmt::format("{:.0f} days", s / 86400);
  return fmt::format("{:.2g} years", s / (365 * 86400));
}

}  // namespace

double available_memory() {
  double avail = 0;
  {
    std::ifstream f("/proc/meminfo");
    std::string key, unit;
    double kb = 0;
    while (f >> key >> kb >> unit)
      if (key == "MemAvailable:") avail = kb * 1024;
  }
  // a cluster job's share (cgroup v2): its limit less what it uses
  std::ifstream mx("/sys/fs/cgroup/memory.max"), cur("/sys/fs/cgroup/memory.current");
  double limit = 0, used = 0;
  if (mx >> limit && cur >> used && limit > used) avail = avail > 0 ? std::min(avail, limit - used) : limit - used;
  // PDLEE_MEMORY_LIMIT=<bytes> (a job's own limit, or the tests')
  if (const char* e = std::getenv("PDLEE_MEMORY_LIMIT")) {
    const double l = std::atof(e);
    if (l > 0) avail = avail > 0 ? std::min(avail, l) : l;
  }
  return avail;
}

Preflight memory_preflight(const Scenario& sc) {
  Preflight p;
  const auto stencil = make_stencil(sc.target.spacing, sc.target.horizon, sc.pd.partial_volume);
  p.particles = estimate_lattice_points(sc.target, SourceLocation{sc.source_file});
  p.directed_bonds = p.particles * stencil.size();  // (an upper bound: the surface has fewer)
  p.memory_bytes = memory_of(double(p.particles), double(p.directed_bonds));
  p.available_bytes = available_memory();
  return p;
}

void run_preflight(const Scenario& sc, const PdBody& b, const TimeStepInfo& ts, int threads, Preflight& p,
                   double contact_limit) {
  p.particles = b.n;
  p.directed_bonds = b.bonds();
  p.memory_bytes = memory_of(double(b.n), double(b.bonds()));
  if (p.available_bytes == 0) p.available_bytes = available_memory();
  p.threads = std::max(1, threads);
  p.steps = ts.steps;
  p.steps_estimated = time_step_adapts(sc);
  if (p.steps_estimated) {  // (the base step without the free-flight one, and the contact limit throughout)
    double dt = sc.time.safety * ts.stable;
    if (sc.time.max_step) dt = std::min(dt, *sc.time.max_step);
    dt = std::min(dt, contact_limit);
    p.steps = static_cast<long>(std::min(9e18, std::ceil(sc.time.end / dt)));
  }
  p.wall_s = double(p.steps) * double(std::max<uint64_t>(b.bonds(), b.n)) * kSecondsPerBondStep / p.threads;
  const std::string how_long = fmt::format(
      "the run would take about {} on {} ({} steps{} of {} directed bonds, time.end {:.4g} s)", duration_text(p.wall_s),
      counted(p.threads, "thread"), p.steps, p.steps_estimated ? ", estimated" : "", b.bonds(), sc.time.end);
  if (p.wall_s > kMaxWallSeconds || p.steps > kMaxSteps)
    p.findings.push_back(how_long + ": check time.end (a bare number is in seconds) and target.spacing");
  else if (p.wall_s > kWarnWallSeconds)
    p.warnings.push_back(how_long);
  double extent = 0;
  for (int d = 0; d < 3; ++d) extent = std::max(extent, b.dims[d] * b.spacing);
  for (size_t k = 0; k < sc.impactors.size(); ++k) {
    const ImpactorSpec& im = sc.impactors[k];
    if (im.diameter > 2 * extent) {
      const double rho = sc.materials[sc.material_index(im.material)].density;
      const double mass = rho * std::numbers::pi / 6 * std::pow(im.diameter, 3);
      p.findings.push_back(fmt::format(
          "impactor {} is a sphere {:.4g} m across ({:.3g} kg) on a target {:.4g} mm across: a bare number is in "
          "metres (write '{:g} mm' for millimetres)",
          k, im.diameter, mass, extent * 1e3, im.diameter));
    }
    const double speed = norm(im.velocity);
    if (speed > 2000)
      p.findings.push_back(fmt::format(
          "impactor {} flies at {:.4g} m/s, beyond erosion and ballistic speeds (write '{:g} m/s' if that is "
          "meant; units: '70 m/s')",
          k, speed, speed));
  }
}

std::string describe(const Preflight& p) {
  std::string s = fmt::format("memory: about {}", bytes_text(p.memory_bytes));
  if (p.available_bytes > 0) s += fmt::format(" (of {} available)", bytes_text(p.available_bytes));
  if (p.steps > 0)
    s += fmt::format("; time: {} steps{}, about {} on {}", p.steps, p.steps_estimated ? " (estimated)" : "",
                     duration_text(p.wall_s), counted(p.threads, "thread"));
  return s;
}

}  // namespace pdlee
