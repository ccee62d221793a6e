#!/usr/bin/env bash
# The run's cost benchmark: wall time, CPU time and peak resident memory of `attitude run` on graphs, each
# run REPEAT times (default 3; the median is printed). Memory must follow the jobs in flight, not the number
# of recordings or inputs: compare a graph on many recordings with the same on few.
#
#   tools/bench-run.sh [-b BINARY] [-j THREADS] [-r REPEAT] GRAPH...
#
#   tools/bench-run.sh configs/tyrex/benchmark.yaml configs/paper/calibration.yaml
#
# BINARY defaults to build/bin/attitude; -b another build's (e.g. an older commit's) gives the baseline of the
# same run, on the same machine, at the same time: report ratios, not absolute seconds.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$root/build/bin/attitude threads=2 repeat=3
while getopts "b:j:r:" o; do
  case $o in b) bin=$OPTARG ;; j) threads=$OPTARG ;; r) repeat=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
(($#)) || { echo "usage: $0 [-b BINARY] [-j THREADS] [-r REPEAT] GRAPH..." >&2; exit 2; }
plugins=$(dirname "$(dirname "$bin")")/lib/attitude/plugins
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-40s %10s %10s %12s\n' graph "wall (s)" "user (s)" "peak (MB)"
for g in "$@"; do
  rows=()
  for ((i = 0; i < repeat; ++i)); do
    /usr/bin/time -f "%e %U %M" -o "$out/time" "$bin" run "$g" -o "$out/run" -q -j "$threads" -p "$plugins" >/dev/null
    rows+=("$(cat "$out/time")")
  done
  # median of each column
  med() { printf '%s\n' "${rows[@]}" | awk -v c="$1" '{print $c}' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
  printf '%-40s %10.2f %10.2f %12.1f\n' "$(basename "$g")" "$(med 1)" "$(med 2)" "$(awk -v k="$(med 3)" 'BEGIN {print k / 1024}')"
done
