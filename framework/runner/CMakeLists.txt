# attitude_runner: running a resolved graph: recordings, jobs, sinks.
# Headers: include/attitude/runner/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_runner STATIC
  src/execute.cpp
  src/jobs.cpp
  src/job_identity.cpp
  src/journal.cpp
  src/read.cpp
  src/resume.cpp
  src/output_dir.cpp
  src/job_limit.cpp
  src/runner.cpp
  src/schedule.cpp
  src/score.cpp
)
target_include_directories(attitude_runner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_runner PUBLIC attitude_experiment attitude_report PRIVATE attitude_warnings yaml-cpp Threads::Threads SQLite::SQLite3)
