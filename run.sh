#!/usr/bin/env bash
# Installs dependencies, builds pdlee and runs a scenario (default: section 5.1, a 2 mm sand grain
# at 70 m/s on the leading edge).
#   ./run.sh [SCENARIO.yaml] [pdlee run options...]
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target pdlee
scenario="${1:-scenarios/blade/leading_edge_sand_impact.yaml}"
[[ $# -gt 0 ]] && shift
exec ./build/pdlee run "$scenario" "$@"
