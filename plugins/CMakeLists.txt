# Every plugin folder plugins/<kind>/<name>/ with a CMakeLists.txt is built:
# a new plugin is a new folder, nothing to list here. (plugins/template/ is the
# out-of-tree template, built by the tests against an install.)
file(GLOB _torsim_plugin_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
list(SORT _torsim_plugin_dirs)
foreach(_file IN LISTS _torsim_plugin_dirs)
  get_filename_component(_dir ${_file} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
