# Google Benchmark targets (run by hand or by `tools/bench.sh`; never part of the test verdict).
find_package(benchmark REQUIRED)
add_executable(attitude_bench bench_filters.cpp)
target_link_libraries(attitude_bench PRIVATE attitude_framework attitude_plugin_sdk benchmark::benchmark)
target_compile_definitions(attitude_bench PRIVATE
  ATTITUDE_TEST_BUILD_PLUGIN_DIR="${ATTITUDE_PLUGIN_BUILD_DIR}"
  ATTITUDE_TEST_DEFAULT_DATASETS="${ATTITUDE_TEST_DATASETS}"
  ATTITUDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# A compile-and-start smoke test: one short repetition of the cheapest benchmark.
add_test(NAME "bench: benchmark binary runs" COMMAND attitude_bench --benchmark_filter=direct/madgwick --benchmark_min_time=0.01)

# A long BROAD recording (a trial tiled), and the peak memory of `attitude run` on it (docs/streaming.md).
add_executable(attitude_long_broad_tool long_broad_main.cpp)
set_target_properties(attitude_long_broad_tool PROPERTIES OUTPUT_NAME attitude_long_broad)
target_link_libraries(attitude_long_broad_tool PRIVATE attitude_long_broad)
add_executable(attitude_bench_memory bench_memory.cpp)
target_link_libraries(attitude_bench_memory PRIVATE attitude_long_broad benchmark::benchmark)
target_compile_definitions(attitude_bench_memory PRIVATE
  ATTITUDE_TEST_BUILD_PLUGIN_DIR="${ATTITUDE_PLUGIN_BUILD_DIR}"
  ATTITUDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ATTITUDE_CLI="$<TARGET_FILE:attitude>")
add_dependencies(attitude_bench_memory attitude)
