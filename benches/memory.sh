#!/usr/bin/env bash
# Peak memory of a sweep against its size: the same plan at 50 000 and at 5 000 000 runs
# of 0.2 s (1 000 speeds x 50 heights, times 100 amplitudes for the large one), each with
# a second grid that repeats some of its runs, so repeats are searched for in both.
#
#   benches/memory.sh [path/to/rollsweep]     (default: target/release/rollsweep)
#
# Prints the peak resident set size (GNU time's "Maximum resident set size") and the wall
# time of each, and their ratio. The large run takes several minutes on two cores.
set -euo pipefail
bin=${1:-target/release/rollsweep}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

spec() { # name, amplitude axis
  cat <<EOF
name = "$1"
[manoeuvre]
kind = "case1"
[sim]
t_end_s = 0.2
[[grid]]
[[grid.axis]]
param = "speed_kmh"
start = 40
stop = 139.9
step = 0.1
[[grid.axis]]
param = "height_m"
start = 0.5
stop = 0.745
step = 0.005
$2
[[grid]]
name = "repeats"
[[grid.axis]]
param = "height_m"
values = [0.55, 0.55, 0.6]
[[grid.axis]]
param = "speed_kmh"
values = [60, 80]
EOF
}

spec memory_50k "" >"$work/small.toml"
spec memory_5m '[[grid.axis]]
param = "amplitude_deg"
start = 0.1
stop = 10
step = 0.1' >"$work/large.toml"

peak() { # spec → "peak_kB wall"
  /usr/bin/time -v "$bin" sweep "$1" --out "$work/out-$(basename "$1" .toml)" --quiet --max-runs 6000000 \
    2>"$work/time.txt" >/dev/null
  local kb wall
  kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/time.txt")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/time.txt")
  echo "$kb $wall"
}

read -r small_kb small_wall < <(peak "$work/small.toml")
echo "50 000 runs:    peak ${small_kb} kB, wall ${small_wall}"
read -r large_kb large_wall < <(peak "$work/large.toml")
echo "5 000 000 runs: peak ${large_kb} kB, wall ${large_wall}"
awk -v a="$large_kb" -v b="$small_kb" 'BEGIN { printf "ratio: %.2f\n", a / b }'
