attitude_add_plugin(robust SOURCES robust.cpp LINK Eigen3::Eigen attitude_error_state_core)
