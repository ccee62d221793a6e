# The ABI header compiles cleanly as C99 and C++17 (and more), its v1 layout is frozen, and a C program
# compiled as C loads plugins through it.
foreach(std 99 11 17)
  add_executable(abi_header_c${std} header_check.c layout_v1.c)
  target_link_libraries(abi_header_c${std} PRIVATE attitude_abi)
  set_target_properties(abi_header_c${std} PROPERTIES C_STANDARD ${std} C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(abi_header_c${std} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME "abi: header compiles as C${std}" COMMAND abi_header_c${std})
endforeach()
foreach(std 11 17 20)
  add_executable(abi_header_cxx${std} header_check.cpp layout_v1.cpp)
  target_link_libraries(abi_header_cxx${std} PRIVATE attitude_abi)
  set_target_properties(abi_header_cxx${std} PROPERTIES CXX_STANDARD ${std} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(abi_header_cxx${std} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME "abi: header compiles as C++${std}" COMMAND abi_header_cxx${std})
endforeach()

# clang's strictest diagnostics, implicit padding included, when clang is installed.
find_program(ATTITUDE_CLANG clang)
if(ATTITUDE_CLANG)
  add_test(NAME "abi: header is clean under clang -Weverything -Wpadded"
           COMMAND ${ATTITUDE_CLANG} -std=c99 -Weverything -Wpadded -Wno-unused-macros -Werror -fsyntax-only
                   -x c ${CMAKE_SOURCE_DIR}/abi/include/attitude/plugin.h)
endif()

# A C program (no C++) that loads a plugin with dlopen and runs 1000 samples through it.
add_executable(abi_c_consumer c_consumer.c)
target_link_libraries(abi_c_consumer PRIVATE attitude_abi ${CMAKE_DL_LIBS} m)
set_target_properties(abi_c_consumer PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_compile_options(abi_c_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
foreach(p madgwick mahony c_complementary)
  add_test(NAME "abi: C consumer runs ${p}" COMMAND abi_c_consumer ${ATTITUDE_PLUGIN_BUILD_DIR}/${p}.so ${p})
endforeach()

# Every plugin exports exactly one dynamic symbol, the entry function.
get_property(_project_plugins GLOBAL PROPERTY ATTITUDE_PROJECT_PLUGINS)
foreach(p ${_project_plugins} c_complementary)
  add_test(NAME "abi: ${p} exports only attitude_negotiate"
           COMMAND ${CMAKE_COMMAND} -DFILE=${ATTITUDE_PLUGIN_BUILD_DIR}/${p}.so -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
endforeach()

# ---------------------------------------------------------------------------------------------------------
# ABI gate (design/abi.md sections 6 and 10.8): the ABI anchor, a shared library built from the header alone
# with -g -Og whose one exported function names every public struct, compared with the released baseline
# abi/baseline/attitude_plugin_v1.abi by abi/check_abi.sh (abidiff with abi/attitude.abignore, a leaf audit,
# and abi-compliance-checker when installed). Without abidiff the tests report "skipped" (exit 77).
add_library(attitude_abi_anchor SHARED ${CMAKE_SOURCE_DIR}/abi/anchor/anchor.c)
target_link_libraries(attitude_abi_anchor PRIVATE attitude_abi)
# No SONAME, like the anchor abi/check_abi.sh builds (the baseline has none; abidiff reports a SONAME change).
set_target_properties(attitude_abi_anchor PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF C_VISIBILITY_PRESET hidden
  NO_SONAME ON LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(attitude_abi_anchor PRIVATE -g -Og -Wall -Wextra -Wpedantic -Werror)
# Never from ccache: the gate reads the header paths in the anchor's debug information, and a cached object
# compiled in another checkout (CCACHE_NOHASHDIR) would name that checkout's header.
set_target_properties(attitude_abi_anchor PROPERTIES C_COMPILER_LAUNCHER "")
find_program(ATTITUDE_BASH bash REQUIRED)
# The baseline's debug information is gcc's: with another compiler check_abi.sh builds its anchor with cc.
set(_abi_anchor_arg "")
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set(_abi_anchor_arg --anchor $<TARGET_FILE:attitude_abi_anchor>)
endif()
add_test(NAME "abi: ABI gate: the current header against the v1 baseline"
         COMMAND ${ATTITUDE_BASH} ${CMAKE_SOURCE_DIR}/abi/check_abi.sh ${_abi_anchor_arg}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/abi-gate/current)
# The gate on scratch copies of the header, one edit each (tests/abi/abi_gate_case.sh says what each must give).
set(_abi_gate_cases
  "append-sample:passes a double appended at the end of att_sample"
  "future:passes the future v2 header (appends to att_sample, att_output, att_filter)"
  "insert-sample:fails a field inserted in the middle of att_sample"
  "remove-slot:fails a removed att_filter slot"
  "ext-state:fails a retyped slot of att_ext_state (reached only through get_extension)"
  "append-param:fails an append to att_param_desc (no size field)"
  "append-swap:fails an append to att_sample that also swaps two fields"
  "frozen:finds no difference at all between the v1 baseline and the frozen v1 header"
  "corrupt-baseline:stops with an error on an unreadable baseline")
set(_abi_gate_tests "abi: ABI gate: the current header against the v1 baseline")
foreach(c IN LISTS _abi_gate_cases)
  string(REGEX MATCH "^[^:]+" case "${c}")
  string(REGEX REPLACE "^[^:]+:" "" title "${c}")
  add_test(NAME "abi: ABI gate ${title}"
           COMMAND ${ATTITUDE_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/abi_gate_case.sh ${case}
                   ${CMAKE_CURRENT_BINARY_DIR}/abi-gate/${case})
  list(APPEND _abi_gate_tests "abi: ABI gate ${title}")
endforeach()
set_tests_properties(${_abi_gate_tests} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "CC=${CMAKE_C_COMPILER}")

# ---------------------------------------------------------------------------------------------------------
# Version skew (design/abi.md section 10.6). tests/abi/frozen/v1 is the released v1 header and never changes
# (frozen/README.md); tests/abi/future is a hypothetical v2 (appends to att_sample, att_output and att_filter,
# ATT_INTERFACE_VERSION 2). The C reference plugin and the C consumer are built against each, and every
# consumer runs every plugin: old readers ignore new fields, new readers honour old sizes.
add_test(NAME "abi: frozen v1 header is unchanged"
         COMMAND ${CMAKE_COMMAND} -E sha256sum ${CMAKE_CURRENT_SOURCE_DIR}/frozen/v1/attitude/plugin.h)
set_tests_properties("abi: frozen v1 header is unchanged" PROPERTIES
  PASS_REGULAR_EXPRESSION "^7d1124ceee303835f3eb508b75eaca345213ad7c589b33c26a7ab301c1674a3d ")

set(_skew_dir ${CMAKE_CURRENT_BINARY_DIR}/skew)
# attitude_skew_module(<target> <output dir> <include dir> <source>): a plugin built like c_complementary.
function(attitude_skew_module target dir include src)
  add_library(${target} MODULE ${src})
  target_include_directories(${target} PRIVATE ${include})
  target_link_libraries(${target} PRIVATE m)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${ARGN} C_VISIBILITY_PRESET hidden
    C_STANDARD 99 C_EXTENSIONS OFF LIBRARY_OUTPUT_DIRECTORY ${dir})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  target_link_options(${target} PRIVATE
    "LINKER:--version-script=${CMAKE_SOURCE_DIR}/cmake/attitude_plugin.map" "LINKER:-z,defs")
endfunction()
attitude_skew_module(abi_skew_c_complementary_v1 ${_skew_dir}/v1 ${CMAKE_CURRENT_SOURCE_DIR}/frozen/v1
                     ${CMAKE_SOURCE_DIR}/abi/examples/c_complementary.c c_complementary)
attitude_skew_module(abi_skew_future_plugin ${_skew_dir}/future ${CMAKE_CURRENT_SOURCE_DIR}/future
                     ${CMAKE_CURRENT_SOURCE_DIR}/future_plugin.c abi_future_complementary)
foreach(v v1 future)
  if(v STREQUAL "v1")
    set(_inc ${CMAKE_CURRENT_SOURCE_DIR}/frozen/v1)
  else()
    set(_inc ${CMAKE_CURRENT_SOURCE_DIR}/future)
  endif()
  add_executable(abi_c_consumer_${v} c_consumer.c)
  target_include_directories(abi_c_consumer_${v} PRIVATE ${_inc})
  target_link_libraries(abi_c_consumer_${v} PRIVATE ${CMAKE_DL_LIBS} m)
  set_target_properties(abi_c_consumer_${v} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_compile_options(abi_c_consumer_${v} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endforeach()
add_executable(abi_future_host future_host.c)
target_include_directories(abi_future_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/future)
target_link_libraries(abi_future_host PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(abi_future_host PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_compile_options(abi_future_host PRIVATE -Wall -Wextra -Wpedantic -Werror)

# Every consumer (host) build runs every plugin build: {v1, current, future} x {v1, current, future}.
set(_skew_consumer_v1 $<TARGET_FILE:abi_c_consumer_v1>)
set(_skew_consumer_current $<TARGET_FILE:abi_c_consumer>)
set(_skew_consumer_future $<TARGET_FILE:abi_c_consumer_future>)
set(_skew_plugin_v1 "$<TARGET_FILE:abi_skew_c_complementary_v1>;c_complementary")
set(_skew_plugin_current "$<TARGET_FILE:c_complementary>;c_complementary")
set(_skew_plugin_future "$<TARGET_FILE:abi_skew_future_plugin>;abi_future_complementary")
# The future plugin tells what it found (once per instance): a v1 or current consumer's 136-byte samples and
# 160-byte outputs, or the future consumer's 144 and 168 bytes, with room for the v2 fields.
set(_skew_log_v1 "future plugin (interface v1): att_sample.hdr.size 136 (no temperature_c: a v1 host), att_output.hdr.size 160 (sample_count not written)")
set(_skew_log_current ${_skew_log_v1})
set(_skew_log_future "future plugin (interface v2): att_sample.hdr.size 144 (temperature_c present, not set), att_output.hdr.size 168 (sample_count written)")
foreach(h v1 current future)
  foreach(p v1 current future)
    set(_cmd ${_skew_consumer_${h}} ${_skew_plugin_${p}})
    if(p STREQUAL "future")
      set(_cmd ${ATTITUDE_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/skew_check.sh expect "${_skew_log_${h}}" ${_cmd})
    endif()
    add_test(NAME "abi: skew: C consumer built for ${h} runs the C plugin built for ${p}" COMMAND ${_cmd})
  endforeach()
endforeach()
# A v2 host's use of the v2 additions: the slot and the output field only when the plugin has them.
add_test(NAME "abi: skew: future host uses the v2 slot and output field of the future plugin"
         COMMAND abi_future_host $<TARGET_FILE:abi_skew_future_plugin> abi_future_complementary v2)
add_test(NAME "abi: skew: future host leaves the v2 additions alone with the current plugin"
         COMMAND abi_future_host $<TARGET_FILE:c_complementary> c_complementary v1)
add_test(NAME "abi: skew: future host leaves the v2 additions alone with the v1 plugin"
         COMMAND abi_future_host $<TARGET_FILE:abi_skew_c_complementary_v1> c_complementary v1)
# The future plugin in the framework's loader (interface v1): attitude plugins and attitude run on the repository's BROAD trial (bitwise the v1 build's estimates).
add_test(NAME "abi: skew: attitude plugins lists the future plugin"
         COMMAND ${ATTITUDE_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/skew_check.sh plugins $<TARGET_FILE:attitude>
                 ${_skew_dir}/future ${_skew_dir}/work-plugins)
add_test(NAME "abi: skew: attitude run gives the future plugin's estimates bitwise equal to the v1 build's"
         COMMAND ${ATTITUDE_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/skew_check.sh run $<TARGET_FILE:attitude>
                 ${_skew_dir}/future ${_skew_dir}/work-run
                 ${CMAKE_SOURCE_DIR}/datasets/broad/01_undisturbed_slow_rotation_A.mat)
foreach(t abi_skew_c_complementary_v1 abi_skew_future_plugin)
  add_test(NAME "abi: skew: ${t} exports only attitude_negotiate"
           COMMAND ${CMAKE_COMMAND} -DFILE=$<TARGET_FILE:${t}> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
endforeach()
