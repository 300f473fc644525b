set(dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
torsim_add_plugin(future-api KIND torsion SOURCES api_mismatch.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
target_compile_definitions(torsim-plugin-torsion-future-api PRIVATE TORSIM_PLUGIN_API_VERSION=99)
torsim_add_plugin(throwing-factory KIND torsion SOURCES throwing_factory.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
torsim_add_plugin(throwing-evaluate KIND torsion SOURCES throwing_evaluate.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
torsim_add_plugin(throwing-ball KIND shape SOURCES throwing_shape.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
torsim_add_plugin(throwing-box KIND shape SOURCES throwing_box.cpp OUTPUT_DIRECTORY ${dir} NO_INSTALL)
add_library(torsim-plugin-torsion-noentry MODULE no_entry.cpp)
set_target_properties(torsim-plugin-torsion-noentry PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${dir})
# The impostor sits in a folder of its own, under the in-tree plugin's file name.
add_library(torsim-impostor-paper MODULE duplicate.cpp)
target_link_libraries(torsim-impostor-paper PRIVATE torsim::sdk)
set_target_properties(torsim-impostor-paper PROPERTIES PREFIX "" OUTPUT_NAME torsim-plugin-torsion-paper
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/duplicate CXX_VISIBILITY_PRESET hidden)
# Manifests that disagree with their file names, in a folder of their own.
set(misnamed ${CMAKE_CURRENT_BINARY_DIR}/misnamed)
foreach(case "foo;Torsion;\"bar\"" "wrong-kind;Normal;\"wrong-kind\"" "Bad_Name;Torsion;\"Bad_Name\"")
  list(GET case 0 file)
  list(GET case 1 kind)
  list(GET case 2 name)
  add_library(torsim-misnamed-${file} MODULE manifest_mismatch.cpp)
  target_link_libraries(torsim-misnamed-${file} PRIVATE torsim::sdk)
  target_compile_definitions(torsim-misnamed-${file} PRIVATE BAD_KIND=${kind} BAD_NAME=${name})
  set_target_properties(torsim-misnamed-${file} PROPERTIES PREFIX "" OUTPUT_NAME torsim-plugin-torsion-${file}
    LIBRARY_OUTPUT_DIRECTORY ${misnamed} CXX_VISIBILITY_PRESET hidden)
  list(APPEND misnamed_targets torsim-misnamed-${file})
endforeach()
set(TORSIM_MISNAMED_PLUGIN_DIR ${misnamed} PARENT_SCOPE)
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
  torsim-plugin-shape-throwing-ball
  torsim-plugin-torsion-noentry torsim-impostor-paper ${misnamed_targets}
  torsim-plugin-torsion-segfault-evaluate torsim-plugin-torsion-faulty
  torsim-plugin-torsion-crash-at-load)
# A plugin compiled as C++23 (torsim is C++20), in a folder of its own: refused,
# the message says to build it as C++20.
torsim_add_plugin(cxx23 KIND torsion SOURCES cxx23.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cxx23 NO_INSTALL)
set_target_properties(torsim-plugin-torsion-cxx23 PROPERTIES CXX_STANDARD 23)
add_dependencies(torsim_bad_plugins torsim-plugin-torsion-cxx23)
set(TORSIM_CXX23_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/cxx23 PARENT_SCOPE)
# combine: refine's classifier with a known answer, in a folder of its own.
torsim_add_plugin(region KIND torsion SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../region/region.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/region NO_INSTALL)
add_dependencies(torsim_bad_plugins torsim-plugin-torsion-region)
set(TORSIM_REGION_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/region PARENT_SCOPE)
