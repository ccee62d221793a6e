# attitude_hosting: plugins: registry and loading, owned instances, parameter text, the magnetometer gate,
# child-process isolation.
# Headers: include/attitude/hosting/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_hosting STATIC
  src/filter_instance.cpp
  src/gate.cpp
  src/isolate.cpp
  src/param_text.cpp
  src/plugin_call.cpp
  src/plugin_description.cpp
  src/plugin_registry.cpp
  src/plugin_scan.cpp
  src/sample_guard.cpp
)
target_include_directories(attitude_hosting PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_hosting PUBLIC attitude_core PRIVATE attitude_warnings Threads::Threads ${CMAKE_DL_LIBS})
# The plugin folder relative to the executable's folder: identical in the build tree and the install tree.
file(RELATIVE_PATH _plugin_rel "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${ATTITUDE_PLUGIN_INSTALL_DIR}")
target_compile_definitions(attitude_hosting PRIVATE ATTITUDE_PLUGIN_DIR_FROM_BIN="${_plugin_rel}")
