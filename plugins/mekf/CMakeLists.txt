attitude_add_plugin(mekf SOURCES mekf.cpp LINK Eigen3::Eigen attitude_error_state_core)
