# The installed package, used as a third party would: the project is installed into a temporary prefix,
# the examples are built out of tree against that prefix alone (find_package(attitude) through
# CMAKE_PREFIX_PATH, and pkg-config through PKG_CONFIG_PATH), and their results are checked against the
# installed `attitude run` on the BROAD trial of the repository (datasets/broad/, no shared data needed).
# Each step is one CTest case running install_test.cmake; the first one installs (a fixture the others
# require).
add_executable(attitude_install_check install_check.cpp)
target_link_libraries(attitude_install_check PRIVATE attitude_framework attitude_warnings)

get_property(_project_plugins GLOBAL PROPERTY ATTITUDE_PROJECT_PLUGINS)
list(APPEND _project_plugins c_complementary)
string(REPLACE ";" "," _plugin_csv "${_project_plugins}")
set(_sanitize_flags "")
if(ATTITUDE_SANITIZE)
  string(JOIN " " _sanitize_flags ${ATTITUDE_SANITIZE_FLAGS})
endif()

set(_args
  -DBUILD_DIR=${CMAKE_BINARY_DIR}
  -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
  -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix
  -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
  -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
  -DBINDIR=${CMAKE_INSTALL_BINDIR}
  -DINCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}
  -DPLUGINS=${_plugin_csv}
  "-DGENERATOR=${CMAKE_GENERATOR}"
  -DCC=${CMAKE_C_COMPILER}
  -DCXX=${CMAKE_CXX_COMPILER}
  -DLAUNCHER=${ATTITUDE_CCACHE}
  "-DEXTRA_FLAGS=${_sanitize_flags}"
  -DCHECK=$<TARGET_FILE:attitude_install_check>
  -DTRIAL=${CMAKE_SOURCE_DIR}/datasets/broad/01_undisturbed_slow_rotation_A.mat)

set(_steps
  "install:cmake --install puts the package into a temporary prefix"
  "plugins:the installed attitude finds the installed plugins without any environment variable"
  "third-party:a C++ SDK plugin builds out of tree with find_package and runs in the installed attitude"
  "c-plugin:a C plugin builds out of tree with find_package or pkg-config and runs in the installed attitude"
  "c-consumer:a C program built with pkg-config matches attitude run through libattitude_host")
foreach(s ${_steps})
  string(REGEX MATCH "^[^:]+" step "${s}")
  string(REGEX REPLACE "^[^:]+:" "" title "${s}")
  add_test(NAME "install: ${title}"
           COMMAND ${CMAKE_COMMAND} ${_args} -DSTEP=${step} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  if(step STREQUAL "install")
    set_tests_properties("install: ${title}" PROPERTIES FIXTURES_SETUP attitude_installed)
  else()
    set_tests_properties("install: ${title}" PROPERTIES FIXTURES_REQUIRED attitude_installed)
  endif()
  set_tests_properties("install: ${title}" PROPERTIES TIMEOUT 300)
endforeach()
