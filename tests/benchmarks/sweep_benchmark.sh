#!/usr/bin/env bash
# Sweep throughput: the same sweep of fig6 runs (RUNS seeds of experiments/paper/fig6, DURATION
# simulated seconds each) with --jobs 1 and with --jobs 2, each repeated REPEATS times; prints the
# runs per minute of each, their medians and the ratio. Runs are independent processes, so on two
# idle cores the ratio approaches 2; other work on the machine lowers it (the load average is
# printed before each measurement).
#
# Usage: tests/benchmarks/sweep_benchmark.sh [BUILD_DIR] [RUNS] [DURATION] [REPEATS]
#        (defaults: build/release, 4 runs, 32 s — the whole experiment —, 1 repeat)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
runs=${2:-4}
duration=${3:-32}
repeats=${4:-1}
cli=$build/bin/counterpoise
[ -x "$cli" ] || { echo "sweep_benchmark: $cli not found" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/bench.yaml" <<YAML
base: $root/experiments/paper/fig6_control_augmentation.yaml
set: {duration: $duration}
seeds: $runs
YAML
"$cli" sweep "$work/bench.yaml" --list >/dev/null

declare -A rates
for r in $(seq "$repeats"); do
  for jobs in 1 2; do
    load=$(cut -d' ' -f1-3 /proc/loadavg)
    start=$(date +%s.%N)
    "$cli" sweep "$work/bench.yaml" --jobs "$jobs" --out "$work/out-$jobs-$r" >/dev/null 2>&1
    end=$(date +%s.%N)
    rate=$(echo "$runs * 60 / ($end - $start)" | bc -l)
    rates[$jobs]="${rates[$jobs]:-} $rate"
    printf 'sweep_benchmark: --jobs %d: %d fig6 runs of %s s in %.1f s wall: %.2f runs/min (load average before: %s)\n' \
      "$jobs" "$runs" "$duration" "$(echo "$end - $start" | bc -l)" "$rate" "$load"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
m1=$(echo "${rates[1]}" | median)
m2=$(echo "${rates[2]}" | median)
printf 'sweep_benchmark: median runs/min: --jobs 1 %.2f, --jobs 2 %.2f; ratio %.2f (target >= 1.8 on 2 idle cores)\n' \
  "$m1" "$m2" "$(echo "$m2 / $m1" | bc -l)"
