# attitude_core: recordings, rotations, errors, metrics, synthetic data, case-insensitive paths, numbers as
# text, the edit distance of "did you mean".
# Headers: include/attitude/core/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_core STATIC
  src/edit_distance.cpp
  src/json.cpp
  src/metrics.cpp
  src/number_text.cpp
  src/path_nocase.cpp
  src/recording.cpp
  src/rotation.cpp
  src/sample_source.cpp
  src/sha256.cpp
  src/text_fields.cpp
  src/stream.cpp
  src/synthetic.cpp
)
target_include_directories(attitude_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_core PUBLIC attitude_abi Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE attitude_warnings )
