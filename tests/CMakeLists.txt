# The test suite (Catch2 v2 through CTest). Tests that need the shared recordings live in
# attitude_data_tests, which reports "Skipped" (exit 77) when they are absent.
find_package(Catch2 REQUIRED)
include(Catch)

set(ATTITUDE_TEST_DATASETS "${CMAKE_SOURCE_DIR}/../shared/datasets" CACHE PATH
    "Default folder of the shared datasets (overridden at run time by ATTITUDE_DATASETS)")
set(ATTITUDE_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/test-plugins)
set(ATTITUDE_TEST_SCAN_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/scan-plugins)

# Test code is compiled at -O1 (it only drives the plugins and the framework, which keep the build type's
# optimisation); Catch2's implementation is compiled once, in catch_impl.cpp.
add_library(attitude_test_support STATIC support/support.cpp support/catch_impl.cpp)
target_compile_options(attitude_test_support PUBLIC -O1)
# Catch2's implementation is the longest compile of the suite and none of the code under test: unoptimised,
# without debug information or sanitizer instrumentation.
set_source_files_properties(support/catch_impl.cpp PROPERTIES COMPILE_OPTIONS
  "-O0;-g0;$<$<BOOL:${ATTITUDE_SANITIZE}>:-fno-sanitize=all>")
target_include_directories(attitude_test_support PUBLIC support)
target_link_libraries(attitude_test_support PUBLIC attitude_framework Catch2::Catch2 PRIVATE attitude_warnings)
target_compile_definitions(attitude_test_support PUBLIC
  ATTITUDE_TEST_BUILD_PLUGIN_DIR="${ATTITUDE_PLUGIN_BUILD_DIR}"
  ATTITUDE_TEST_PLUGIN_DIR="${ATTITUDE_TEST_PLUGIN_DIR}"
  ATTITUDE_TEST_SCAN_PLUGIN_DIR="${ATTITUDE_TEST_SCAN_PLUGIN_DIR}"
  ATTITUDE_TEST_DEFAULT_DATASETS="${ATTITUDE_TEST_DATASETS}"
  ATTITUDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ATTITUDE_BINARY_DIR="${CMAKE_BINARY_DIR}"
  ATTITUDE_CLI="$<TARGET_FILE:attitude>")


# A long BROAD recording (a trial tiled) and a child's peak memory: the memory test and benchmark
# (docs/streaming.md).
add_library(attitude_long_broad STATIC support/long_broad.cpp support/peak_memory.cpp)
target_include_directories(attitude_long_broad PUBLIC support)
target_link_libraries(attitude_long_broad PUBLIC attitude_framework PRIVATE PkgConfig::MATIO attitude_warnings)

file(GLOB _unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
# The unit tests run the plugin checker in process, with its allocation counter.
add_executable(attitude_unit_tests support/main_unit.cpp ${_unit_sources} $<TARGET_OBJECTS:attitude_alloc_counter>)
target_link_libraries(attitude_unit_tests PRIVATE attitude_test_support attitude_checker attitude_warnings yaml-cpp attitude_long_broad
  PkgConfig::MATIO ZLIB::ZLIB SQLite::SQLite3 nlohmann_json::nlohmann_json)
# test_sdk_helpers.cpp includes the plugin SDK headers.
target_link_libraries(attitude_unit_tests PRIVATE attitude_plugin_sdk)
if(ATTITUDE_SANITIZE)
  # The robustness tests crash plugins on purpose (SIGSEGV in a child process) and check that the host reports
  # that signal: AddressSanitizer must leave SIGSEGV alone (handle_segv=0) for the signal to reach the parent.
  # A segfault elsewhere still fails its test.
  catch_discover_tests(attitude_unit_tests TEST_PREFIX "unit: " PROPERTIES ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:handle_segv=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
else()
  catch_discover_tests(attitude_unit_tests TEST_PREFIX "unit: ")
endif()

if(ATTITUDE_DATA_TESTS)
file(GLOB _data_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/*.cpp)
add_executable(attitude_data_tests support/main_data.cpp ${_data_sources})
target_link_libraries(attitude_data_tests PRIVATE attitude_test_support attitude_warnings yaml-cpp)
# The development set (84 smartphone recordings) is unpacked once per machine into the attitude cache before
# any data test runs (tools/dev-datasets.sh: checksum, then xz; nothing when it is already there or when the
# shared datasets have no archive).
add_test(NAME "dev-set: unpack" COMMAND ${CMAKE_SOURCE_DIR}/tools/dev-datasets.sh ${ATTITUDE_TEST_DATASETS})
set_tests_properties("dev-set: unpack" PROPERTIES FIXTURES_SETUP dev_set)
catch_discover_tests(attitude_data_tests TEST_PREFIX "data: " PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED dev_set)
endif()

add_subdirectory(abi)
add_subdirectory(plugins)
add_subdirectory(slurm)
add_subdirectory(host)
add_subdirectory(install)
add_dependencies(attitude_unit_tests attitude test_plugins_all)
if(ATTITUDE_DATA_TESTS)
  add_dependencies(attitude_data_tests attitude test_plugins_all)
endif()

if(ATTITUDE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# `attitude check-plugin` on every plugin the project builds and installs, one test each (CI runs them
# all; tests/unit/test_check_plugin.cpp also runs the checker on the misbehaving test plugins).
get_property(_attitude_project_plugins GLOBAL PROPERTY ATTITUDE_PROJECT_PLUGINS)
# The test programs load the project's plugins from the build tree: building a test program builds them.
add_dependencies(attitude_unit_tests ${_attitude_project_plugins} c_complementary)
if(ATTITUDE_DATA_TESTS)
  add_dependencies(attitude_data_tests ${_attitude_project_plugins} c_complementary)
endif()
foreach(p IN LISTS _attitude_project_plugins ITEMS c_complementary)
  add_test(NAME "check-plugin: ${p}" COMMAND attitude check-plugin $<TARGET_FILE:${p}>)
endforeach()

# The Python binding (python/attitude) over libattitude_host.
add_subdirectory(python)

# The HTML report in headless Chromium (skipped without /usr/bin/chromium).
add_subdirectory(browser)
