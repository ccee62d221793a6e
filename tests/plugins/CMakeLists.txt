# Tiny plugins built to be rejected by the loader or to misbehave at run time; they land in
# test-plugins/ (never on the default search path). Each one breaks exactly one rule.
set(_bad no_entry bad_version duplicate_id default_out_of_range)
add_custom_target(test_plugins_all)
foreach(name ${_bad})
  add_library(test_${name} MODULE ${name}.c)
  target_link_libraries(test_${name} PRIVATE attitude_abi)
  set_target_properties(test_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} C_STANDARD 99
    C_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${ATTITUDE_TEST_PLUGIN_DIR})
  add_dependencies(test_plugins_all test_${name})
endforeach()

# A C++ plugin built with the SDK, exercising every parameter type, the exception guard and the state
# extension (tests/unit/test_sdk.cpp).
attitude_add_plugin(sdk_probe SOURCES sdk_probe.cpp OUTPUT_DIRECTORY ${ATTITUDE_TEST_PLUGIN_DIR} NO_INSTALL LINK Threads::Threads)
add_dependencies(test_plugins_all sdk_probe)

# C filters that conform except for one defect each, for the plugin checker (tests/unit/test_check_plugin.cpp):
# crashes (SIGSEGV on a zero accelerometer), hangs (endless loop on a NaN gyro), allocates (claims
# ATT_CAP_REALTIME_SAFE, mallocs in update), conjugate (outputs q_body_from_world).
foreach(name crashes hangs allocates conjugate)
  add_library(test_${name} MODULE ${name}.c misbehaving.h)
  target_link_libraries(test_${name} PRIVATE attitude_abi m)
  set_target_properties(test_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} C_STANDARD 99
    C_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${ATTITUDE_TEST_PLUGIN_DIR})
  target_compile_options(test_${name} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${ATTITUDE_WERROR}>:-Werror>)
  add_dependencies(test_plugins_all test_${name})
endforeach()
# The defect of `crashes` is deliberate: in a sanitizer build it stays uninstrumented, so its null store is a
# real SIGSEGV (not a sanitizer report).
if(ATTITUDE_SANITIZE)
  target_compile_options(test_crashes PRIVATE -fno-sanitize=all)
endif()

# Filters that misbehave on purpose (NaN, non-unit, errors, exceptions without a guard, writes past the
# output, slowness, crashes), for the host's robustness tests (tests/unit/test_hostile.cpp).
add_library(test_hostile MODULE hostile.cpp)
target_link_libraries(test_hostile PRIVATE attitude_abi Threads::Threads)
set_target_properties(test_hostile PROPERTIES PREFIX "" OUTPUT_NAME hostile CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${ATTITUDE_TEST_PLUGIN_DIR})
add_dependencies(test_plugins_all test_hostile)
if(ATTITUDE_SANITIZE)
  target_compile_options(test_hostile PRIVATE -fno-sanitize=all)  # its crash is a real SIGSEGV
endif()

# Plugin files that are hostile to whoever scans them (tests/unit/test_plugin_scan.cpp), in a folder of their
# own, scan-plugins/: a param_count beyond its array, garbage tables, a hang, exit() and a thread that aborts
# later in attitude_negotiate, an abort in a constructor; and a working filter that records each process that
# loads it.
foreach(name lying_count garbage_tables scan_hangs scan_exits ctor_aborts thread_aborts records_load)
  add_library(test_scan_${name} MODULE scan/${name}.c)
  target_link_libraries(test_scan_${name} PRIVATE attitude_abi m Threads::Threads)
  set_target_properties(test_scan_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} C_STANDARD 99
    C_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${ATTITUDE_TEST_SCAN_PLUGIN_DIR})
  if(ATTITUDE_SANITIZE)
    target_compile_options(test_scan_${name} PRIVATE -fno-sanitize=all)  # their faults are real signals
  endif()
  add_dependencies(test_plugins_all test_scan_${name})
endforeach()
