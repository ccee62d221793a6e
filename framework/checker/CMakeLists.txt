# attitude_checker: the plugin conformance checker's checks (the allocation counter is in its program only).
# Headers: include/attitude/checker/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_checker STATIC
  src/checks.cpp
  src/checks_conventions.cpp
  src/checks_hostile.cpp
  src/checks_library.cpp
  src/checks_lifecycle.cpp
  src/checks_parameters.cpp
  src/checks_realtime.cpp
  src/checks_support.cpp
  src/checks_update_batch.cpp
  src/plugin_check.cpp
)
target_include_directories(attitude_checker PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_checker PUBLIC attitude_core attitude_hosting PRIVATE attitude_warnings Threads::Threads)
# The allocation counter interposes malloc & co.: only the programs that run checks link it (the
# attitude-check-plugin program and the unit tests), never the attitude program or a library.
add_library(attitude_alloc_counter OBJECT src/alloc_counter.cpp)
target_link_libraries(attitude_alloc_counter PRIVATE attitude_checker attitude_warnings)
