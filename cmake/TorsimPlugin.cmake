# torsim_add_plugin(NAME KIND <kind> SOURCES ...
#                   [OUTPUT_DIRECTORY dir] [NO_INSTALL])
#
# KIND is one of TORSIM_PLUGIN_KINDS (normal, torsion, ...: the kinds of
# torsim/plugin_kinds.hpp, set by torsim's own CMakeLists and by torsimConfig.cmake).
# Builds a torsim plugin: a shared object named torsim-plugin-<kind>-<name>.so
# with hidden visibility (only the Boost.DLL entry point is exported),
# linked against torsim::sdk, placed where torsim finds it and installed to
# <libdir>/torsim/plugins: out of tree, that of the torsim found (whose
# prefix is the project's default install prefix, torsimConfig.cmake), so
# `cmake --install build` makes the plugin part of that torsim. The in-tree
# plugins use this very function.
function(torsim_add_plugin NAME)
  cmake_parse_arguments(ARG "NO_INSTALL" "KIND;OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(NOT ARG_KIND IN_LIST TORSIM_PLUGIN_KINDS)
    message(FATAL_ERROR "torsim_add_plugin(${NAME}): KIND must be one of ${TORSIM_PLUGIN_KINDS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "torsim_add_plugin(${NAME}): no SOURCES")
  endif()
  _torsim_plugin_target(torsim-plugin-${ARG_KIND}-${NAME} ${ARGN})
endfunction()

# torsim_add_plugin_library(NAME SOURCES ... [OUTPUT_DIRECTORY dir] [NO_INSTALL])
#
# Several plugins that share their sources, as one shared object
# torsim-plugin-<name>.so (its registration: TORSIM_PLUGIN_LIBRARY with a
# TORSIM_PLUGIN_ENTRY per plugin, plugin.hpp). NAME is a lowercase identifier.
function(torsim_add_plugin_library NAME)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(NOT NAME MATCHES "^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
    message(FATAL_ERROR "torsim_add_plugin_library(${NAME}): the name must be a lowercase identifier")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "torsim_add_plugin_library(${NAME}): no SOURCES")
  endif()
  _torsim_plugin_target(torsim-plugin-${NAME} ${ARGN})
endfunction()

# The shared object of a plugin or a plugin library (internal).
function(_torsim_plugin_target target)
  cmake_parse_arguments(ARG "NO_INSTALL" "KIND;OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE torsim::sdk)
  if(TARGET torsim_warnings)
    target_link_libraries(${target} PRIVATE torsim_warnings)
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${target}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON)
  # $ORIGIN-relative in the build tree as in the install (plugins sit in
  # <libdir>/torsim/plugins): no absolute build path, and no empty entry.
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/../.." BUILD_WITH_INSTALL_RPATH ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  elseif(DEFINED TORSIM_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TORSIM_PLUGIN_OUTPUT_DIR})
  endif()
  if(ARG_NO_INSTALL)
    return()
  endif()
  if(DEFINED TORSIM_PLUGIN_INSTALL_DIR)  # torsim's own build: one target builds all its plugins
    set_property(GLOBAL APPEND PROPERTY TORSIM_IN_TREE_PLUGINS ${target})
    set(dest ${TORSIM_PLUGIN_INSTALL_DIR})
  elseif(DEFINED TORSIM_PLUGIN_INSTALL_RELDIR)  # out of tree: where the installed torsim looks
    set(dest ${TORSIM_PLUGIN_INSTALL_RELDIR})
  else()
    include(GNUInstallDirs)
    set(dest ${CMAKE_INSTALL_LIBDIR}/torsim/plugins)
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION ${dest})
endfunction()
