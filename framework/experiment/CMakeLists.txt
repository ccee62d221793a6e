# attitude_experiment: YAML graphs and what a run produced (run.json, tables).
# Headers: include/attitude/experiment/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_experiment STATIC
  src/graph.cpp
  src/graph_kinds.cpp
  src/graph_yaml.cpp
  src/inputs/broad.cpp
  src/inputs/tyrex.cpp
  src/kinds.cpp
  src/provenance.cpp
  src/sweep.cpp
  src/results.cpp
  src/selection.cpp
  src/sinks/estimates.cpp
  src/sinks/metrics.cpp
  src/sinks/recording_stats.cpp
  src/sinks/report.cpp
  src/sinks/series.cpp
  src/sinks/sink_common.cpp
)
# The version run.json records (attitude_version()).
set_source_files_properties(src/provenance.cpp PROPERTIES COMPILE_DEFINITIONS ATTITUDE_VERSION_STRING="${PROJECT_VERSION}")
# The git revision it records (attitude_revision()): a header written at every build, changed only when the
# revision is.
set(_attitude_revision_header ${CMAKE_CURRENT_BINARY_DIR}/generated/attitude_git_revision.h)
add_custom_target(attitude_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${_attitude_revision_header}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${_attitude_revision_header} VERBATIM)
target_include_directories(attitude_experiment PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_experiment PUBLIC attitude_core attitude_io attitude_sensors attitude_smartphone attitude_hosting PRIVATE attitude_warnings yaml-cpp)
add_dependencies(attitude_experiment attitude_git_revision)
target_include_directories(attitude_experiment PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
