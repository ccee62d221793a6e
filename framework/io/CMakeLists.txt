# attitude_io: text tables (read and written), MAT files and their structure check, the BROAD and Qualisys readers.
# Headers: include/attitude/io/. It may use only the areas it links below (CMake enforces the direction:
# a header of an area it does not link is not on its include path).
add_library(attitude_io STATIC
  src/broad.cpp
  src/broad_packed.cpp
  src/packed_columns.cpp
  src/mat5_check.cpp
  src/mat_file.cpp
  src/output_files.cpp
  src/qualisys.cpp
  src/table_writer.cpp
  src/text_reader.cpp
)
target_include_directories(attitude_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(attitude_io PUBLIC attitude_core PRIVATE attitude_warnings PkgConfig::MATIO ZLIB::ZLIB)
