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

# The Python binding (ctypes over libattitude_host): <prefix>/<libdir>/python3/dist-packages/attitude, where it
# finds <prefix>/<libdir>/libattitude_host.so by walking up from its own folder.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/attitude DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
        PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)

# The licence, beside the package's documentation.
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
