#!/usr/bin/env bash
# The paper's section 5 studies (scenarios/studies/s5_*.yaml) at the paper's 0.5 mm resolution
# with `pdlee study`, one after another, timed: the measurement behind docs/performance.md
# ("The paper's studies") and docs/studies.md. Resumable like `pdlee study` itself: run it again
# after an interruption and only the missing cases run (the times printed are then this run's).
#   bench/paper_studies.sh [JOBS] [STUDY ...]    defaults: 2 jobs (one thread each), every s5 study
# Results in results/studies/<study>/ (study.csv, plots/, report.md); times in results/studies/times.md.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${1:-2}
shift || true
STUDIES=("$@")
if [[ ${#STUDIES[@]} -eq 0 ]]; then
  STUDIES=(s5_2_velocity s5_3_size s5_4_angle s5_4_3_position s5_5_repeated_impacts)
fi
cmake --build build -j"$(nproc)" --target pdlee >/dev/null
mkdir -p results/studies
log=results/studies/times.md
echo "| study | cases | wall |" >"$log"
echo "|---|---|---|" >>"$log"
total0=$(date +%s)
for s in "${STUDIES[@]}"; do
  t0=$(date +%s)
  build/pdlee study "scenarios/studies/$s.yaml" --jobs "$JOBS"
  t1=$(date +%s)
  n=$(($(wc -l <"results/studies/$s/study.csv") - 1))
  echo "| $s | $n | $(((t1 - t0) / 60)) min $(((t1 - t0) % 60)) s |" >>"$log"
done
total1=$(date +%s)
echo "| all | | $(((total1 - total0) / 60)) min $(((total1 - total0) % 60)) s |" >>"$log"
cat "$log"
