# Unit tests of the C host API (libattitude_host), written and compiled as C99, strict warnings.
add_executable(host_api_tests test_host_api.c)
target_link_libraries(host_api_tests PRIVATE attitude_host Threads::Threads m)
target_compile_definitions(host_api_tests PRIVATE ATTITUDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(host_api_tests PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(host_api_tests PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_dependencies(host_api_tests test_plugins_all)

set(_host_tests library_info open_file_and_list open_search_default open_search_folders open_file_errors
    null_handles create_errors params order_of_calls push_forms_agree init outputs_and_flags push_n_errors
    plugin_errors hostile_plugins threads recordings)
foreach(t ${_host_tests})
  add_test(NAME "host: ${t}" COMMAND host_api_tests ${t} ${ATTITUDE_PLUGIN_BUILD_DIR} ${ATTITUDE_TEST_PLUGIN_DIR})
  # The default search must work with no environment at all.
  set_tests_properties("host: ${t}" PROPERTIES ENVIRONMENT_MODIFICATION "ATTITUDE_PLUGIN_PATH=unset:")
endforeach()

# The library exports the atth_* functions and nothing else (the framework and libstdc++ stay inside).
add_test(NAME "host: libattitude_host exports only atth_ functions"
         COMMAND ${CMAKE_COMMAND} -DFILE=$<TARGET_FILE:attitude_host> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_host_exports.cmake)

# clang's strictest diagnostics on the header, implicit padding included, when clang is installed.
find_program(ATTITUDE_CLANG clang)
if(ATTITUDE_CLANG)
  add_test(NAME "host: host.h is clean under clang -Weverything -Wpadded"
           COMMAND ${ATTITUDE_CLANG} -std=c99 -Weverything -Wpadded -Wno-unused-macros -Werror -fsyntax-only
                   -I${CMAKE_SOURCE_DIR}/abi/include -x c ${CMAKE_SOURCE_DIR}/host/c_api/include/attitude/host.h)
endif()

# No built executable or shared object has an empty or relative RPATH/RUNPATH entry (the loader would search the
# current folder): `readelf -d` on every one of them.
find_program(ATTITUDE_READELF NAMES ${CMAKE_READELF} readelf)
if(ATTITUDE_READELF)
  add_test(NAME "host: no RUNPATH entry resolves against the current folder"
           COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_BINARY_DIR} -DREADELF=${ATTITUDE_READELF}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_runpath.cmake)
endif()
