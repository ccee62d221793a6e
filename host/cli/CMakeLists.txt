# The `attitude` command-line program. `attitude check-plugin` runs the checker's own program, installed beside
# it, so that this program links no allocation counter.
add_executable(attitude main.cpp)
target_link_libraries(attitude PRIVATE attitude_framework attitude_warnings CLI11::CLI11)
add_dependencies(attitude attitude_check_plugin)
install(TARGETS attitude RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
