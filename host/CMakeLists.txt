# The programs and the library on top of the framework, each in its folder:
#   cli/      the `attitude` command-line program
#   checker/  `attitude-check-plugin`, the conformance checker's program (`attitude check-plugin` runs it)
#   c_api/    libattitude_host, the C host API for C programs
add_subdirectory(checker)
add_subdirectory(cli)
add_subdirectory(c_api)

# The installed CMake package (find_package(attitude)) and pkg-config files; host/ is the last folder
# configured, so every exported target exists by now.
include(${PROJECT_SOURCE_DIR}/cmake/AttitudeInstall.cmake)
