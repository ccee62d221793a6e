# The header-only C++ plugin SDK (not part of the ABI) and one folder per filter plugin.
add_library(attitude_plugin_sdk INTERFACE)
add_library(attitude::plugin_sdk ALIAS attitude_plugin_sdk)
target_include_directories(attitude_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_plugin_sdk INTERFACE attitude_abi)
target_compile_features(attitude_plugin_sdk INTERFACE cxx_std_17)
set_target_properties(attitude_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
install(TARGETS attitude_plugin_sdk EXPORT attitudeTargets)
install(FILES sdk/include/attitude/plugin_sdk.hpp sdk/include/attitude/plugin_math.hpp
              sdk/include/attitude/plugin_frame.hpp sdk/include/attitude/plugin_eigen.hpp
              sdk/include/attitude/plugin_quaternion_kf.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/attitude)

# The error-state Kalman filter core that mekf and robust share (header-only, in shared/; a folder without a
# CMakeLists.txt, so not a plugin). Not installed: it is the two plugins' code, not part of the SDK.
add_library(attitude_error_state_core INTERFACE)
target_include_directories(attitude_error_state_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/shared)
target_link_libraries(attitude_error_state_core INTERFACE Eigen3::Eigen)

# Every folder with a CMakeLists.txt is a plugin (each calls attitude_add_plugin()).
file(GLOB _attitude_plugin_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _attitude_plugin_dirs)
foreach(dir ${_attitude_plugin_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
