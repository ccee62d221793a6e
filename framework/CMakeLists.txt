# libattitude: the framework (math, recordings, readers, metrics, plugin loader, graphs, runner).
# Every source file under src/ belongs to the library (one concern per file).
file(GLOB _framework_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(attitude_framework STATIC ${_framework_sources})
add_library(attitude::framework ALIAS attitude_framework)
target_include_directories(attitude_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_framework
  PUBLIC attitude_abi Eigen3::Eigen
  PRIVATE attitude_warnings yaml-cpp PkgConfig::MATIO ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS})
# The plugin folder relative to the executable's folder: identical in the build tree and the install tree.
file(RELATIVE_PATH _plugin_rel "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${ATTITUDE_PLUGIN_INSTALL_DIR}")
target_compile_definitions(attitude_framework PRIVATE ATTITUDE_PLUGIN_DIR_FROM_BIN="${_plugin_rel}")
