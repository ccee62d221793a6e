# libattitude_host: the C host API (include/attitude/host.h) over the framework's plugin loader, a shared
# library that exports the atth_* functions alone (version script; the framework is linked in statically).
add_library(attitude_host SHARED src/host_api.cpp src/host_data.cpp)
add_library(attitude::host ALIAS attitude_host)
target_include_directories(attitude_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_host PUBLIC attitude_abi PRIVATE attitude_framework attitude_warnings ${CMAKE_DL_LIBS})
# The plugin folder relative to the library's folder: identical in the build tree and the install tree.
file(RELATIVE_PATH _host_plugin_rel "/prefix/${CMAKE_INSTALL_LIBDIR}" "/prefix/${ATTITUDE_PLUGIN_INSTALL_DIR}")
target_compile_definitions(attitude_host PRIVATE
  ATTITUDE_HOST_PLUGIN_DIR_FROM_LIB="${_host_plugin_rel}"
  ATTITUDE_HOST_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${ATTITUDE_PLUGIN_INSTALL_DIR}"
  ATTITUDE_HOST_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(attitude_host PROPERTIES
  EXPORT_NAME host
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/attitude_host.map
  # No RUNPATH in the build tree either, as installed (see host/cli/CMakeLists.txt).
  BUILD_WITH_INSTALL_RPATH ON)
target_link_options(attitude_host PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/attitude_host.map"
  "LINKER:-z,defs" "LINKER:--exclude-libs,ALL" "LINKER:--as-needed")
install(TARGETS attitude_host EXPORT attitudeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/attitude/host.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/attitude)
