# `attitude-check-plugin`: the plugin conformance checker as a program of its own, with the allocation counter
# that its "realtime" check needs (it interposes malloc & co., so it is linked here and in the unit tests only).
add_executable(attitude_check_plugin main.cpp $<TARGET_OBJECTS:attitude_alloc_counter>)
set_target_properties(attitude_check_plugin PROPERTIES OUTPUT_NAME attitude-check-plugin BUILD_WITH_INSTALL_RPATH ON)
target_link_libraries(attitude_check_plugin PRIVATE attitude_checker attitude_warnings CLI11::CLI11)
install(TARGETS attitude_check_plugin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
