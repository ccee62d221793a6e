#!/usr/bin/env bash
# One-stop set-up for a fresh Debian 12 machine (run as root, or with sudo available):
#
#   tools/bootstrap.sh run     install what is missing, build the program and plugins (Release), run configs/broad.yaml
#   tools/bootstrap.sh test    install what is missing, then the tests on the real recordings in the Release
#                              build (<BUILD_DIR>), every other test under AddressSanitizer +
#                              UndefinedBehaviorSanitizer (one clang build, <BUILD_DIR>-asan), then every fuzz
#                              target for FUZZ_SECONDS (60) each (tools/fuzz.sh, clang, <BUILD_DIR>-fuzz)
#   tools/bootstrap.sh quick   the Release build + the whole test suite (what a developer runs between changes)
#
# Every mode first unpacks the smartphone benchmark's development set (84 recordings) into the attitude
# cache, once per machine (tools/dev-datasets.sh), when the shared datasets hold it.
#
# Environment: BUILD_DIR (default: build), JOBS (default: all cores), FUZZ_SECONDS (default 60),
# ATTITUDE_DATASETS (the shared recordings; default ../shared/datasets beside the checkout).
set -euo pipefail

mode=${1:-run}
case "$mode" in run | test | quick) ;; *) echo "usage: $0 run|test|quick" >&2; exit 2 ;; esac

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# ccache (the build's compiler launcher) hashes paths relative to the checkout, so a fresh clone elsewhere
# reuses what an earlier one compiled (debug information then names the earlier clone's folder).
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
build=${BUILD_DIR:-$root/build}
jobs=${JOBS:-$(nproc)}

# To build and run.
packages=(g++ cmake ninja-build pkg-config ccache libeigen3-dev libyaml-cpp-dev catch2 libmatio-dev zlib1g-dev
          libbenchmark-dev libcli11-dev libsqlite3-dev nlohmann-json3-dev xz-utils)
if [ "$mode" != run ]; then
  # clang: the sanitizer test build, the ABI header's strictest compile test and the fuzz targets
  # (libclang-rt-14-dev: the sanitizer runtimes and libFuzzer).
  # python3-numpy: the Python binding's tests; python3-venv, python3-pip, python3-setuptools, python3-wheel: its
  # offline `pip install ./python` test. make: the C consumer example's Makefile.
  # slurm-wlm and munge: the sweep-on-Slurm test starts a one-node cluster (tests/slurm/; ~4 MB download).
  # chromium: the HTML report's browser test renders it headless (zlib decodes the screenshot).
  # abigail-tools, abi-compliance-checker, abi-dumper: the ABI gate (abi/check_abi.sh; baseline by abigail 2.2-2).
  packages+=(clang libclang-rt-14-dev python3-numpy python3-venv python3-pip python3-setuptools python3-wheel make
             slurm-wlm munge chromium
             abigail-tools abi-compliance-checker abi-dumper)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "== [${SECONDS} s] installing: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The development set, once per machine (checksum, then xz; nothing to do when it is there or absent).
echo "== [${SECONDS} s] the development set of the smartphone benchmark"
if dev=$("$root/tools/dev-datasets.sh"); then
  echo "${dev:-not in the shared datasets: the configs and tests use the six unpacked recordings}"
else
  echo "the development set could not be unpacked (see above): the configs and tests use the six unpacked recordings" >&2
fi

if [ "$mode" = test ]; then
  # The tests that crunch the real recordings run in the Release build (a minute; ten or more under the
  # sanitizers).
  echo "== [${SECONDS} s] configuring and building the data tests in $build (Release)"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j "$jobs" --target attitude_data_tests attitude_unit_tests
  echo "== [${SECONDS} s] running the data tests and the GCC-pinned output hashes (Release)"
  data=0
  # The filters' pinned output hashes are GCC's (tests/unit/test_plugin_outputs_pinned.cpp): asserted here.
  (cd "$build" && ctest --output-on-failure -j "$jobs" -R '^(data|dev-set):|^unit:.*(bitwise those recorded|pinned bit for bit)') || data=$?
  echo "== [${SECONDS} s] data tests done (status $data)"
  # The sanitizer build is the test build: Release-only behaviour is covered by `quick` and by `run`, the gcc
  # warnings by both. clang: it compiles the Eigen-heavy filters under both sanitizers in about half of gcc's
  # time, and it is the fuzz targets' compiler anyway.
  echo "== [${SECONDS} s] configuring and building in $build-asan (clang, AddressSanitizer + UndefinedBehaviorSanitizer)"
  # -O1 -g1: the sanitizers' usual optimisation level, line tables for their reports, a faster build.
  CC=clang CXX=clang++ cmake -S "$root" -B "$build-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DATTITUDE_SANITIZE=ON \
    -DATTITUDE_DATA_TESTS=OFF \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" >/dev/null
  cmake --build "$build-asan" -j "$jobs"
  # The fuzz targets' clang build runs at the lowest priority beside the test suite: it takes only the CPU
  # time the tests leave idle (they wait on child processes, timeouts, a Slurm cluster, a browser).
  echo "== [${SECONDS} s] building the fuzz targets in $build-fuzz in the background (log: $build-fuzz/build.log)"
  mkdir -p "$build-fuzz"
  # -O0: a faster build; the same FUZZ_OPT below, or the fuzzing step would rebuild at -O1.
  export FUZZ_OPT=${FUZZ_OPT:--O0}
  FUZZ_BUILD_DIR="$build-fuzz" FUZZ_JOBS="$jobs" nice -n 19 "$root/tools/fuzz.sh" --build-only \
    >"$build-fuzz/build.log" 2>&1 &
  fuzz_build=$!
  echo "== [${SECONDS} s] running the test suite under AddressSanitizer + UndefinedBehaviorSanitizer"
  suite=0
  (cd "$build-asan" && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j "$jobs") || suite=$?
  echo "== [${SECONDS} s] test suite done (status $suite); waiting for the fuzz build"
  if ! wait "$fuzz_build"; then
    cat "$build-fuzz/build.log"
    echo "== [${SECONDS} s] the fuzz build failed" >&2
    exit 1
  fi
  ((data == 0)) || exit "$data"
  ((suite == 0)) || exit "$suite"
  echo "== [${SECONDS} s] fuzzing every target for ${FUZZ_SECONDS:-60} s"
  FUZZ_BUILD_DIR="$build-fuzz" FUZZ_JOBS="$jobs" exec "$root/tools/fuzz.sh" "${FUZZ_SECONDS:-60}"
fi

echo "== [${SECONDS} s] configuring and building in $build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
if [ "$mode" = run ]; then
  # The program and the plugins only: the test suites, benchmarks and fuzz targets are for `test` and `quick`.
  cmake --build "$build" -j "$jobs" --target attitude_program
else
  cmake --build "$build" -j "$jobs"
fi

if [ "$mode" = run ]; then
  echo "== [${SECONDS} s] running configs/broad.yaml"
  cd "$root"
  exec "$build/bin/attitude" run configs/broad.yaml
fi

echo "== [${SECONDS} s] running the test suite (Release)"
cd "$build"
exec ctest --output-on-failure -j "$jobs"
