# The `attitude` command-line program. `attitude check-plugin` runs the checker's own program, installed beside
# it, so that this program links no allocation counter.
add_executable(attitude main.cpp plugin_json.cpp text_layout.cpp)
target_link_libraries(attitude PRIVATE attitude_framework attitude_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(attitude attitude_check_plugin)
# No RUNPATH in the build tree either (the installed program has none): CMake would otherwise give the build-tree
# program the HDF5 folder of matio's link line plus an empty entry (the current folder) for its install-time
# rewrite. Every library it needs is on the loader's default path. tests/host/check_runpath.cmake checks.
set_target_properties(attitude PROPERTIES BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS attitude RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
