set(dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
torsim_add_plugin(future-api KIND torsion SOURCES api_mismatch.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
target_compile_definitions(torsim-plugin-torsion-future-api PRIVATE TORSIM_PLUGIN_API_VERSION=99)
torsim_add_plugin(throwing-factory KIND torsion SOURCES throwing_factory.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
torsim_add_plugin(throwing-evaluate KIND torsion SOURCES throwing_evaluate.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
add_library(torsim-plugin-torsion-noentry MODULE no_entry.cpp)
set_target_properties(torsim-plugin-torsion-noentry PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${dir})
# The impostor sits in a folder of its own.
torsim_add_plugin(duplicate KIND torsion SOURCES duplicate.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/duplicate NO_INSTALL)
# A plugin that crashes in evaluate, in a folder of its own (discovery is not the point).
torsim_add_plugin(segfault-evaluate KIND torsion SOURCES segfault_evaluate.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/crashing NO_INSTALL)
torsim_add_plugin(faulty KIND torsion SOURCES faulty.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/crashing NO_INSTALL)
# A library that crashes the process loading it, in a folder of its own.
torsim_add_plugin(crash-at-load KIND torsion SOURCES crash_at_load.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/crash_at_load NO_INSTALL)
set(TORSIM_CRASH_AT_LOAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/crash_at_load PARENT_SCOPE)
set(TORSIM_CRASHING_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/crashing PARENT_SCOPE)
set(TORSIM_BAD_PLUGIN_DIR ${dir} PARENT_SCOPE)
set(TORSIM_DUPLICATE_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/duplicate PARENT_SCOPE)
add_custom_target(torsim_bad_plugins DEPENDS torsim-plugin-torsion-future-api
  torsim-plugin-torsion-throwing-factory torsim-plugin-torsion-throwing-evaluate
  torsim-plugin-torsion-noentry torsim-plugin-torsion-duplicate
  torsim-plugin-torsion-segfault-evaluate torsim-plugin-torsion-faulty
  torsim-plugin-torsion-crash-at-load)
