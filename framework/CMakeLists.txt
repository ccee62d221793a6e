# The framework, one static library per area, each with its headers under include/attitude/<area>/:
#
#   core <- io <- sensors <- smartphone
#   core <- hosting
#   {core, io, sensors, smartphone, hosting} <- experiment <- report <- runner
#   {core, hosting} <- checker
#
# (docs/architecture.md). attitude_framework links every area but the checker, for the programs on top.
foreach(area core io sensors smartphone hosting experiment report runner checker)
  add_subdirectory(${area})
endforeach()
add_library(attitude_framework INTERFACE)
add_library(attitude::framework ALIAS attitude_framework)
target_link_libraries(attitude_framework INTERFACE attitude_core attitude_io attitude_sensors attitude_smartphone
  attitude_hosting attitude_experiment attitude_report attitude_runner)
