#!/usr/bin/env bash
# Installs dependencies, checks the formatting, builds pdlee and its tests, and runs the test suite.
#   ./test.sh [ctest options...]   e.g. ./test.sh -L physics
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps
scripts/check-format  # .clang-format on every C++ file (scripts/check-format --fix formats them)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
cd build
exec ctest --output-on-failure -j"$(nproc)" "$@"
