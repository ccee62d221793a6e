# Install rules of the package itself (included by host/CMakeLists.txt once every target exists):
#   <libdir>/cmake/attitude/   attitudeConfig.cmake, its version file, the exported targets (attitude::abi,
#                              attitude::plugin_sdk, attitude::host), AttitudePlugin.cmake with
#                              attitude_add_plugin() and the plugins' version script
#   <libdir>/pkgconfig/        attitude.pc (libattitude_host + headers), attitude-plugin.pc (headers only)
# Both are relocatable: the CMake files find the prefix from their own folder, the .pc files from
# ${pcfiledir}, so `cmake --install build --prefix P` works for any P.
include(CMakePackageConfigHelpers)

set(ATTITUDE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/attitude)
set(_attitude_gen ${PROJECT_BINARY_DIR}/cmake-package)

install(EXPORT attitudeTargets NAMESPACE attitude:: FILE attitudeTargets.cmake
        DESTINATION ${ATTITUDE_CMAKE_INSTALL_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/attitudeConfig.cmake.in
  ${_attitude_gen}/attitudeConfig.cmake
  INSTALL_DESTINATION ${ATTITUDE_CMAKE_INSTALL_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR ATTITUDE_PLUGIN_INSTALL_DIR)
# 0.x: a new minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${_attitude_gen}/attitudeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${_attitude_gen}/attitudeConfig.cmake ${_attitude_gen}/attitudeConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/AttitudePlugin.cmake ${CMAKE_CURRENT_LIST_DIR}/attitude_plugin.map
        DESTINATION ${ATTITUDE_CMAKE_INSTALL_DIR})

file(RELATIVE_PATH ATTITUDE_PC_PREFIX_FROM_PCDIR "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" ATTITUDE_PC_PREFIX_FROM_PCDIR "${ATTITUDE_PC_PREFIX_FROM_PCDIR}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/attitude.pc.in ${_attitude_gen}/attitude.pc @ONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/attitude-plugin.pc.in ${_attitude_gen}/attitude-plugin.pc @ONLY)
install(FILES ${_attitude_gen}/attitude.pc ${_attitude_gen}/attitude-plugin.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The Python binding (ctypes over libattitude_host) goes where the system's python3 searches under the prefix,
# and finds <prefix>/<libdir>/libattitude_host.so by walking up from its own folder. Debian's python3 searches
# /usr/lib/python3/dist-packages and <prefix>/lib/python3.X/dist-packages for /usr/local; other systems
# <prefix>/lib/python3.X/site-packages. ATTITUDE_PYTHON_INSTALL_DIR (relative to the prefix) overrides; for
# any other prefix, `pip install ./python` is the way (python/README.md).
if(NOT ATTITUDE_PYTHON_INSTALL_DIR)
  find_program(ATTITUDE_INSTALL_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(ATTITUDE_INSTALL_PYTHON3 NAMES python3)
  set(_py_dir lib/python3/dist-packages)
  if(ATTITUDE_INSTALL_PYTHON3)
    execute_process(COMMAND ${ATTITUDE_INSTALL_PYTHON3} -c
      "import sysconfig; print('deb' if 'deb_system' in sysconfig.get_scheme_names() else 'other', sysconfig.get_python_version())"
      OUTPUT_VARIABLE _py_info OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _py_rc)
    if(_py_rc EQUAL 0)
      separate_arguments(_py_info)
      list(GET _py_info 0 _py_kind)
      list(GET _py_info 1 _py_ver)
      if(_py_kind STREQUAL "deb" AND CMAKE_INSTALL_PREFIX STREQUAL "/usr")
        set(_py_dir lib/python3/dist-packages)
      elseif(_py_kind STREQUAL "deb")
        set(_py_dir lib/python${_py_ver}/dist-packages)
      else()
        set(_py_dir lib/python${_py_ver}/site-packages)
      endif()
    endif()
  endif()
  set(ATTITUDE_PYTHON_INSTALL_DIR ${_py_dir} CACHE STRING "Where the Python package is installed, relative to the prefix")
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/attitude DESTINATION ${ATTITUDE_PYTHON_INSTALL_DIR}
        PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)

# The licence, beside the package's documentation.
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
