# attitude_report: a results folder as one self-contained HTML page.
# Headers: include/attitude/report/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_report STATIC
  src/charts.cpp
  src/distributions.cpp
  src/html.cpp
  src/input.cpp
  src/model.cpp
  src/provenance.cpp
  src/svg.cpp
)
target_include_directories(attitude_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_report PUBLIC attitude_experiment PRIVATE attitude_warnings)
