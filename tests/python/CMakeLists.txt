# The Python binding (python/attitude: ctypes over libattitude_host), tested with unittest. Debian's
# /usr/bin/python3 comes first (tools/bootstrap.sh installs python3-numpy for it); without numpy the test
# reports "Skipped" (exit 77).
find_program(ATTITUDE_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(ATTITUDE_PYTHON3 NAMES python3)
if(NOT ATTITUDE_PYTHON3)
  message(STATUS "python3 not found: the Python binding's tests are not registered")
  return()
endif()
add_test(NAME "python: attitude binding" COMMAND ${ATTITUDE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.py)
# In a sanitizer build libattitude_host needs the AddressSanitizer runtime loaded before python3 itself.
set(_python_asan "")
if(ATTITUDE_SANITIZE)
  # libstdc++ is preloaded too: the runtime's __cxa_throw interceptor needs the real one at start-up.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6 OUTPUT_VARIABLE _libstdcxx
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  # python3 itself is not leak-free at exit; the binding's memory errors are still reported.
  set(_python_asan "LD_PRELOAD=${ATTITUDE_ASAN_RUNTIME}:${_libstdcxx};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;")
endif()
set_tests_properties("python: attitude binding" PROPERTIES
  SKIP_RETURN_CODE 77
  ENVIRONMENT "${_python_asan}PYTHONPATH=${PROJECT_SOURCE_DIR}/python;ATTITUDE_HOST_LIBRARY=$<TARGET_FILE:attitude_host>;ATTITUDE_CLI=$<TARGET_FILE:attitude>;ATTITUDE_PLUGIN_DIR=${ATTITUDE_PLUGIN_BUILD_DIR};ATTITUDE_TEST_PLUGIN_DIR=${ATTITUDE_TEST_PLUGIN_DIR};ATTITUDE_PROJECT_VERSION=${PROJECT_VERSION};PYTHONDONTWRITEBYTECODE=1"
  ENVIRONMENT_MODIFICATION "ATTITUDE_PLUGIN_PATH=unset:")

# `pip install ./python` offline into a fresh venv from this build, then the package used with no environment.
add_test(NAME "python: pip install into a venv, offline, from this build"
         COMMAND ${ATTITUDE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.py ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/pip-install)
set_tests_properties("python: pip install into a venv, offline, from this build" PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600)
if(ATTITUDE_SANITIZE)
  # A sanitizer build's library needs the AddressSanitizer runtime preloaded; the Release build tests it.
  set_tests_properties("python: pip install into a venv, offline, from this build" PROPERTIES DISABLED TRUE)
endif()

# The example script runs through (against this build, as the binding's tests).
add_test(NAME "python: examples/score_broad.py runs" COMMAND ${ATTITUDE_PYTHON3} ${PROJECT_SOURCE_DIR}/python/examples/score_broad.py)
set_tests_properties("python: examples/score_broad.py runs" PROPERTIES
  ENVIRONMENT "${_python_asan}PYTHONPATH=${PROJECT_SOURCE_DIR}/python;ATTITUDE_HOST_LIBRARY=$<TARGET_FILE:attitude_host>;PYTHONDONTWRITEBYTECODE=1"
  ENVIRONMENT_MODIFICATION "ATTITUDE_PLUGIN_PATH=unset:"
  PASS_REGULAR_EXPRESSION "run ok: True")
