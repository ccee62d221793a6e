# SPDX-License-Identifier: MIT
# attitude_add_plugin(<name> SOURCES <files...> [LINK <targets...>] [OUTPUT_DIRECTORY <dir>] [NO_INSTALL])
#
# Builds a filter plugin as a MODULE library `<name>.so` that exports only the entry symbol
# `attitude_negotiate`: hidden visibility, a version script, -z defs (no undefined symbols left to the
# host) and --exclude-libs,ALL (static dependencies stay private). C and C++ sources are both accepted;
# C++ plugins get the header-only SDK (attitude/plugin_sdk.hpp) on their include path.
get_filename_component(_attitude_plugin_map "${CMAKE_CURRENT_LIST_DIR}/attitude_plugin.map" ABSOLUTE)

function(attitude_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "attitude_add_plugin(${name}): SOURCES is required")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  if(TARGET attitude::plugin_sdk)
    target_link_libraries(${name} PRIVATE attitude::plugin_sdk)
  else()
    target_link_libraries(${name} PRIVATE attitude_plugin_sdk)
  endif()
  if(ARG_LINK)
    target_link_libraries(${name} PRIVATE ${ARG_LINK})
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    if(DEFINED ATTITUDE_PLUGIN_BUILD_DIR)
      set(ARG_OUTPUT_DIRECTORY ${ATTITUDE_PLUGIN_BUILD_DIR})
    else()
      set(ARG_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endif()
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY}
    LINK_DEPENDS ${_attitude_plugin_map})
  if(NOT APPLE)
    target_link_options(${name} PRIVATE
      "LINKER:--version-script=${_attitude_plugin_map}" "LINKER:-z,defs" "LINKER:--exclude-libs,ALL")
  else()
    target_link_options(${name} PRIVATE "LINKER:-exported_symbol,_attitude_negotiate")
  endif()
  if(TARGET attitude_warnings)
    target_link_libraries(${name} PRIVATE attitude_warnings)
  endif()
  if(NOT ARG_NO_INSTALL AND DEFINED ATTITUDE_PLUGIN_INSTALL_DIR)
    install(TARGETS ${name} LIBRARY DESTINATION ${ATTITUDE_PLUGIN_INSTALL_DIR})
    # The project's own plugins, for tests that check every one of them.
    set_property(GLOBAL APPEND PROPERTY ATTITUDE_PROJECT_PLUGINS ${name})
  endif()
endfunction()
