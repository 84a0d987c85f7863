#!/usr/bin/env bash
# Installs dependencies, builds pdlee and runs a scenario (default: section 5.1, a 2 mm sand grain
# at 70 m/s on the leading edge).
#   ./run.sh [SCENARIO.yaml] [pdlee run options...]     e.g. ./run.sh --threads 2 (the default scenario)
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target pdlee
# Options alone (./run.sh --threads 2) run the default scenario: otherwise the first option would be
# taken for the scenario file and pdlee would stop with "scenario is required".
scenario=scenarios/blade/leading_edge_sand_impact.yaml
if [[ $# -gt 0 && "$1" != -* ]]; then
  scenario="$1"
  shift
fi
exec ./build/pdlee run "$scenario" "$@"
