# Fuzz targets, one per reader (tests/fuzz/README.md).
#
# ATTITUDE_FUZZ=ON (clang; tools/fuzz.sh): each fuzz_<name>.cpp is a libFuzzer target compiled and linked with
# -fsanitize=fuzzer (plus ATTITUDE_SANITIZE's address,undefined; the fuzz build also compiles everything,
# the framework included, with -fsanitize=fuzzer-no-link through CMAKE_C_FLAGS/CMAKE_CXX_FLAGS, so the
# readers are coverage-instrumented). ATTITUDE_FUZZ=OFF: the same sources are linked with fuzz_main.cpp, a
# main() that replays files, and CTest runs every target over its seed corpus and its regression inputs.
set(ATTITUDE_FUZZ_TARGETS broad_mat broad_csv tyrex_text phone_recording qualisys manifest wmm graph graph_expand run_json
    calibration_set)

get_property(_fuzz_plugins GLOBAL PROPERTY ATTITUDE_PROJECT_PLUGINS)
add_custom_target(fuzz_all)

foreach(name IN LISTS ATTITUDE_FUZZ_TARGETS)
  set(t fuzz_${name})
  if(ATTITUDE_FUZZ)
    add_executable(${t} fuzz_${name}.cpp)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${t} fuzz_${name}.cpp fuzz_main.cpp)
  endif()
  target_link_libraries(${t} PRIVATE attitude_framework attitude_warnings)
  target_compile_definitions(${t} PRIVATE
    ATTITUDE_FUZZ_PLUGIN_DIR="${ATTITUDE_PLUGIN_BUILD_DIR}"
    ATTITUDE_FUZZ_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_all ${t})

  # Replay the seeds and the regression inputs (libFuzzer: -runs=0 runs the given corpora once).
  set(_inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND _inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  if(ATTITUDE_BUILD_TESTS)
    if(ATTITUDE_FUZZ)
      add_test(NAME "fuzz-replay: ${name}" COMMAND ${t} -runs=0 ${_inputs})
    else()
      add_test(NAME "fuzz-replay: ${name}" COMMAND ${t} ${_inputs})
    endif()
  endif()
endforeach()

# The graph targets resolve against the project's plugins.
if(_fuzz_plugins)
  add_dependencies(fuzz_graph ${_fuzz_plugins})
  add_dependencies(fuzz_graph_expand ${_fuzz_plugins})
endif()
if(ATTITUDE_FUZZ)
  # clang links the sanitizer and libFuzzer runtimes statically into the executable, which exports their
  # symbols to what it dlopen()s: the instrumented plugins are left with those symbols undefined, so their
  # -z defs is relaxed in this build (the last -z option wins).
  # The graph target reads only their descriptors: they are built without optimisation or debug
  # information, which halves this build's time.
  foreach(p IN LISTS _fuzz_plugins)
    target_link_options(${p} PRIVATE "LINKER:-z,undefs")
    target_compile_options(${p} PRIVATE -O0 -g0)
  endforeach()
endif()
