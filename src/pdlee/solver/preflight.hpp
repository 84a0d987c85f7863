#pragma once
// What a run will ask of the machine, and runs that cannot be meant: `pdlee check` prints it and
// `pdlee run` acts on it before the first step (docs/reliability.md, "Before the run").
//  - memory: an estimate from the lattice fill and the stencil, before anything large is
//    allocated; `run` refuses one above the machine's available memory (/proc/meminfo);
//  - wall time: the steps (an estimate where the step adapts) x directed bonds x the measured cost
//    per directed bond-step, over the threads;
//  - findings that need `--yes`: more than kMaxSteps steps (250 times the paper's 40,000) or an
//    estimated wall time above kMaxWallSeconds, a grain larger than twice the target's largest
//    extent (a bare `diameter: 1` is a metre), a grain faster than 2 km/s; a run estimated above
//    an hour gets a warning.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct PdBody;
struct TimeStepInfo;

struct Preflight {
  uint64_t particles = 0, directed_bonds = 0;  // before the build: the fill's count, bonds an upper bound
  double memory_bytes = 0;
  double available_bytes = 0;  // MemAvailable; 0: unknown
  long steps = 0;
  bool steps_estimated = false;  // the step adapts
  double wall_s = 0;
  int threads = 1;
  std::vector<std::string> findings;  // each needs --yes
  std::vector<std::string> warnings;  // printed only
};

// The cost per directed bond-step on one thread, whole step, rounded up from what small bodies
// take (2.6 ns: the fracture plate, 4,000 particles; the 157k blade takes about 1.5 ns).
constexpr double kSecondsPerBondStep = 3e-9;
constexpr long kMaxSteps = 10'000'000;
constexpr double kMaxWallSeconds = 6 * 3600.0, kWarnWallSeconds = 3600.0;
// Memory: a base, per particle and per directed bond: the peak RSS (GNU time) of the blade at 1
// and 0.5 mm (29 and 180 MB; the plastic law, snapshots) and of the fracture plate (12 MB), rounded up.
constexpr double kBaseBytes = 12e6, kBytesPerParticle = 200, kBytesPerBond = 9.5;

// Before the build: the particles the lattice fill gives and the memory the run will need.
Preflight memory_preflight(const Scenario& sc);
// After the build: exact counts, the memory again, the steps and wall time, the grains.
// contact_limit: Simulation::contact_limit() at the start (with grains): an adapting step is
// taken as the smaller of it and the base step throughout, an upper bound on the steps.
void run_preflight(const Scenario& sc, const PdBody& b, const TimeStepInfo& ts, int threads, Preflight& p,
                   double contact_limit = std::numeric_limits<double>::infinity());
// The memory available to the run (bytes; 0: unknown): /proc/meminfo's MemAvailable, within the
// cgroup's memory.max (a cluster job's share) and the environment's PDLEE_MEMORY_LIMIT (bytes).
double available_memory();
// "memory: about 188 MB (of 20.1 GB available); time: 1197 steps (estimated), about 4 s on 2 threads"
std::string describe(const Preflight& p);

}  // namespace pdlee
