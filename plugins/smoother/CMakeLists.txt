attitude_add_plugin(smoother SOURCES robust_smoother.cpp LINK Eigen3::Eigen attitude_error_state_core)
