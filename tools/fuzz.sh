#!/usr/bin/env bash
# Fuzzes the readers with libFuzzer (tests/fuzz/README.md):
#
#   tools/fuzz.sh [SECONDS] [TARGET...]
#   tools/fuzz.sh --build-only [TARGET...]     configure and build, do not fuzz
#
# Configures a clang build with the fuzz targets (CC=clang CXX=clang++ -DATTITUDE_FUZZ=ON
# -DATTITUDE_SANITIZE=ON, and -fsanitize=fuzzer-no-link for everything it compiles, so the framework's
# readers are coverage-instrumented as well as address/undefined-sanitized), builds the targets and runs each
# for SECONDS (default 60) with -max_total_time, starting from its seed corpus tests/fuzz/corpus/<name>/ (and
# with the dictionary tests/fuzz/dict/<name>.dict where there is one).
# TARGET is a name such as broad_mat (default: every tests/fuzz/fuzz_<name>.cpp). At most FUZZ_JOBS targets
# (default 2: the machine has 2 cores) run at once.
#
# Prints per target the executions run, the size of the corpus it grew and whether it found anything, and
# exits non-zero if any target crashed, leaked, timed out, ran out of memory or printed a sanitizer report.
# A finding is left in <build>/fuzz-work/<name>/artifacts/ (crash-*, leak-*, timeout-*, oom-*); replay it with
# <build>/fuzz/fuzz_<name> FILE. The grown corpus stays in <build>/fuzz-work/<name>/corpus/ (delete the
# folder to start again from the seeds); the committed seeds are never written to.
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), FUZZ_JOBS (default 2), FUZZ_TIMEOUT (seconds one input
# may take before it counts as a hang; default 25), FUZZ_RSS_MB (resident memory limit; default 2048),
# FUZZ_MALLOC_MB (the largest single allocation; default the resident limit), FUZZ_OPT (optimisation;
# default -O1), FUZZ_ARGS (more libFuzzer options), FUZZ_CMAKE_ARGS (more configure options).
#
# Warnings are not errors in this build (ATTITUDE_WERROR=OFF): the other builds enforce them, and a clang-only
# warning in code under test must not stop the fuzzing of it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=60
build_only=0
if [ "${1:-}" = --build-only ]; then
  build_only=1
  shift
elif [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${FUZZ_JOBS:-2}
timeout=${FUZZ_TIMEOUT:-25}
# -O1: the sanitizers' usual level. tools/bootstrap.sh test (CI) builds at -O0, which compiles the framework
# in about 60 % of the time, for 60 s of fuzzing per target.
opt=${FUZZ_OPT:--O1}
# libFuzzer's own limits: 2 GB resident, and no single allocation above it. The MAT-file readers bound what
# libmatio may allocate before it reads a file (framework/io/src/mat5_check.cpp), so a damaged .mat costs them
# no more than a real one; anything that still asks for that much memory is a finding.
rss_mb=${FUZZ_RSS_MB:-2048}
malloc_mb=${FUZZ_MALLOC_MB:-$rss_mb}

all=()
for f in "$root"/tests/fuzz/fuzz_*.cpp; do
  n=$(basename "$f" .cpp)
  n=${n#fuzz_}
  [ "$n" = main ] || all+=("$n")
done
targets=("$@")
((${#targets[@]})) || targets=("${all[@]}")
for t in "${targets[@]}"; do
  if [ ! -f "$root/tests/fuzz/fuzz_$t.cpp" ]; then
    echo "fuzz.sh: unknown target '$t' (known: ${all[*]})" >&2
    exit 2
  fi
done

echo "== configuring $build (clang, ATTITUDE_FUZZ=ON, ATTITUDE_SANITIZE=ON)"
# shellcheck disable=SC2086
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DATTITUDE_FUZZ=ON -DATTITUDE_SANITIZE=ON -DATTITUDE_BUILD_TESTS=OFF -DATTITUDE_BUILD_BENCHMARKS=OFF \
  -DATTITUDE_WERROR=OFF -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$opt -g1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$opt -g1 -DNDEBUG" \
  ${FUZZ_CMAKE_ARGS:-} >/dev/null
echo "== building ${targets[*]}"
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$build" -j "$jobs" --target "${build_targets[@]}"
((build_only)) && exit 0

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

run_one() {
  local t=$1 work=$build/fuzz-work/$1
  mkdir -p "$work/corpus" "$work/artifacts"
  rm -f "$work/artifacts/"*
  local rc=0 dict=()
  [ -f "$root/tests/fuzz/dict/$t.dict" ] && dict=(-dict="$root/tests/fuzz/dict/$t.dict")
  # shellcheck disable=SC2086
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb="$rss_mb" -malloc_limit_mb="$malloc_mb" -report_slow_units="$timeout" \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" "${dict[@]}" ${FUZZ_ARGS:-} \
    "$work/corpus" "$root/tests/fuzz/corpus/$t" >"$work/log" 2>&1 || rc=$?
  echo "$rc" >"$work/rc"
}

echo "== fuzzing ${#targets[@]} target(s) for ${seconds} s each, $jobs at a time (logs: $build/fuzz-work/<name>/log)"
running=0
for t in "${targets[@]}"; do
  if ((running >= jobs)); then
    wait -n || true
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
wait || true

status=0
printf '%-18s %14s %8s  %s\n' target executions corpus result
for t in "${targets[@]}"; do
  work=$build/fuzz-work/$t
  rc=$(cat "$work/rc" 2>/dev/null || echo 1)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  corpus=$(find "$work/corpus" -type f | wc -l)
  artifacts=$(find "$work/artifacts" -type f | sort)
  report=$(grep -E -m1 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:|SUMMARY: ' "$work/log" || true)
  if [ "$rc" = 0 ] && [ -z "$artifacts" ] && [ -z "$report" ]; then
    result="nothing found"
  else
    result="FOUND (exit $rc): ${report:-see log}${artifacts:+; artifacts: $(echo $artifacts)}"
    status=1
  fi
  printf '%-18s %14s %8s  %s\n' "$t" "${execs:-?}" "$corpus" "$result"
done
exit $status
