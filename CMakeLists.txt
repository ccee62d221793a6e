cmake_minimum_required(VERSION 3.20)
project(attitude VERSION 0.1.0 DESCRIPTION "Attitude estimation framework with a stable C plugin ABI"
        LANGUAGES C CXX)

option(ATTITUDE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ATTITUDE_BUILD_TESTS "Build the test suite" ON)
# The tests on the real recordings (attitude_data_tests): on by default; the sanitizer build of
# tools/bootstrap.sh test leaves them to the Release build, where they take a minute instead of ten.
option(ATTITUDE_DATA_TESTS "Build the tests on the shared recordings (with ATTITUDE_BUILD_TESTS)" ON)
option(ATTITUDE_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(ATTITUDE_WERROR "Treat warnings as errors in project code" ON)
# libFuzzer targets of tests/fuzz (clang only; tools/fuzz.sh configures such a build). OFF: the same sources build
# as plain programs that replay the committed seed corpus and regression inputs under CTest.
option(ATTITUDE_FUZZ "Build tests/fuzz as libFuzzer targets (clang, with ATTITUDE_SANITIZE)" OFF)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(ATTITUDE_CCACHE ccache)
if(ATTITUDE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${ATTITUDE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ATTITUDE_CCACHE})
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# Warnings for project code (third-party headers are included as SYSTEM).
add_library(attitude_warnings INTERFACE)
target_compile_options(attitude_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${ATTITUDE_WERROR}>:-Werror>)

if(ATTITUDE_SANITIZE)
  # ATTITUDE_SANITIZE_FLAGS: what this build's own code and the test suite's out-of-tree builds compile and link
  # with; ATTITUDE_ASAN_RUNTIME: the shared AddressSanitizer runtime, which a program that is not instrumented
  # (python3 loading the binding) must preload.
  set(ATTITUDE_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND NOT ATTITUDE_FUZZ)
    # clang links its runtime statically into executables and leaves shared libraries to find it there;
    # -shared-libasan links the shared runtime into every binary instead, as gcc does, so plugins and
    # libattitude_host keep -z defs. Its folder is not on the loader's path: an rpath names it.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                    OUTPUT_VARIABLE ATTITUDE_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(_asan_dir "${ATTITUDE_ASAN_RUNTIME}" DIRECTORY)
    list(APPEND ATTITUDE_SANITIZE_FLAGS -shared-libasan -Wl,-rpath,${_asan_dir} -Wno-unused-command-line-argument)
  else()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE ATTITUDE_ASAN_RUNTIME
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  add_compile_options(${ATTITUDE_SANITIZE_FLAGS} -fno-sanitize-recover=undefined)
  add_link_options(${ATTITUDE_SANITIZE_FLAGS})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # gcc's flow analysis is weaker under ASan's instrumentation and reports -Wmaybe-uninitialized inside the
    # standard library (std::function in <regex>); the Release build keeps the warning an error.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

# Where plugins land in the build tree (the host searches it by default).
set(ATTITUDE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/attitude/plugins)
# The build tree mirrors the install layout (bin/, <libdir>/attitude/plugins/), so the host finds its
# plugins relative to itself in both.
set(ATTITUDE_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/${ATTITUDE_PLUGIN_INSTALL_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
include(AttitudePlugin)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# zlib: the MAT-file structure check inflates compressed variables (framework/io/src/mat5_check.cpp).
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)  # the results journal, results.sqlite (Debian: libsqlite3-dev)

add_subdirectory(abi)
add_subdirectory(plugins)
add_subdirectory(framework)
add_subdirectory(host)

# `attitude_program`: what a run needs and nothing else (the program and the project's plugins), for the
# first run (tools/bootstrap.sh run) without the tests, benchmarks and fuzz targets.
get_property(_attitude_program_plugins GLOBAL PROPERTY ATTITUDE_PROJECT_PLUGINS)
add_custom_target(attitude_program)
add_dependencies(attitude_program attitude ${_attitude_program_plugins})

if(ATTITUDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ATTITUDE_FUZZ OR ATTITUDE_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
