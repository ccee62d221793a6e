# attitude_smartphone: the smartphone benchmark's readers, manifest and pipeline (Michel et al.).
# Headers: include/attitude/smartphone/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_smartphone STATIC
  src/manifest.cpp
  src/pipeline.cpp
  src/readers.cpp
)
target_include_directories(attitude_smartphone PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_smartphone PUBLIC attitude_core attitude_io attitude_sensors PRIVATE attitude_warnings )
