#!/usr/bin/env bash
# ICPF against CONDENSATION at the same N in real tracking: `posestream track` on
# one thread, the two algorithms alternating run by run, and the mean per-frame
# filter step (per_frame.csv's filter_ms: prediction, criteria and re-draws,
# bottom layer, estimate; decode and evidence excluded) of each run.
#   bench/icpf_vs_condensation.sh DATASET MODEL_FILE [CAMERAS] [SEEDS] [PARTICLES]
# ICPF_FLAGS (environment): more `track` flags for the ICPF runs only.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"
model="$2"
cameras="${3:-C1 C2}"
seeds="${4:-1 2 3}"
particles="${5:-500}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf '%-6s %-5s %-13s %10s %10s %10s %14s\n' camera seed algorithm filter_ms evaluated pruned joint_err_mm
order=(icpf condensation)
for cam in $cameras; do
  for seed in $seeds; do
    for alg in "${order[@]}"; do
      "$build/client/posestream" track --dataset "$dataset" --model "$model" --camera "$cam" \
        --algorithm "$alg" --particles "$particles" --seed "$seed" --threads 1 \
        $([ "$alg" = icpf ] && echo "${ICPF_FLAGS:-}") --out "$work/${cam}_${seed}_$alg" >/dev/null 2>&1
    done
    order=("${order[1]}" "${order[0]}")  # the other one first next time
    for alg in icpf condensation; do
      /usr/bin/python3 - "$work/${cam}_${seed}_$alg/per_frame.csv" "$cam" "$seed" "$alg" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
mean = lambda key: statistics.mean(float(r[key]) for r in rows)
print(f"{sys.argv[2]:<6} {sys.argv[3]:<5} {sys.argv[4]:<13} {mean('filter_ms'):>10.3f} "
      f"{mean('particles_evaluated'):>10.0f} {mean('particles_pruned'):>10.0f} {mean('joint_error_mm'):>14.1f}")
PY
    done
  done
done | tee "$work/table.txt"
# Each ICPF run against the CONDENSATION run of the same camera and seed.
/usr/bin/python3 - "$work/table.txt" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) == 7 and f[2] in ("icpf", "condensation"):
        runs.setdefault((f[0], f[1]), {})[f[2]] = float(f[3])
saving = [1 - r["icpf"] / r["condensation"] for r in runs.values() if len(r) == 2]
cheaper = sum(s > 0 for s in saving)
print(f"ICPF cheaper in {cheaper} of {len(saving)} pairs; saving median "
      f"{100 * statistics.median(saving):.1f} %, range {100 * min(saving):.1f} to {100 * max(saving):.1f} %")
PY
