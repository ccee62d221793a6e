# attitude_sensors: alignment onto a grid, calibration, QSF detectors, the earth reference (WMM, normal gravity).
# Headers: include/attitude/sensors/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_sensors STATIC
  src/align.cpp
  src/calibration_acc.cpp
  src/calibration_common.cpp
  src/calibration_gyro.cpp
  src/calibration_mag.cpp
  src/calibration_set.cpp
  src/earth_reference.cpp
  src/gravity.cpp
  src/qsf.cpp
  src/wmm.cpp
)
target_include_directories(attitude_sensors PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_sensors PUBLIC attitude_core attitude_io PRIVATE attitude_warnings )
