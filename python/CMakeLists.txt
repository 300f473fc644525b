# The Python module `torsim` (pybind11, Debian's python3): torsim/__init__.py
# and the extension _torsim, laid out in the build tree as in an install,
#   <build>/<libdir>/python3/dist-packages/torsim/
# so `PYTHONPATH=<build>/lib/python3/dist-packages /usr/bin/python3 -c "import torsim"`
# works from the build tree, and the same with <prefix> after `cmake --install`.
# One $ORIGIN-relative RUNPATH reaches libtorsim_core in both.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3, which has the python3-* packages")
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "torsim's Python module needs Debian's pybind11-dev and python3-dev "
                      "(cmake/install-deps.sh installs them), or configure with -DTORSIM_PYTHON=OFF")
endif()

set(TORSIM_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "where the torsim Python package is installed, relative to the prefix")
set(_pkg ${PROJECT_BINARY_DIR}/${TORSIM_PYTHON_DIR}/torsim)

pybind11_add_module(torsim_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(torsim_python PROPERTIES
  OUTPUT_NAME _torsim
  LIBRARY_OUTPUT_DIRECTORY ${_pkg}
  INSTALL_RPATH "$ORIGIN/../../..")
file(RELATIVE_PATH _pkg_to_lib /${TORSIM_PYTHON_DIR}/torsim /${CMAKE_INSTALL_LIBDIR})
set_target_properties(torsim_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_pkg_to_lib}")
target_compile_definitions(torsim_python PRIVATE TORSIM_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(torsim_python PRIVATE torsim_engine_private yaml-cpp nlohmann_json::nlohmann_json
                      torsim_warnings)
# The front ends share how a study's progress is shown (core/app/progress.hpp).
target_include_directories(torsim_python PRIVATE ${PROJECT_SOURCE_DIR}/core/app)

# The pure-Python part, copied next to the extension at build time.
set(_py_sources __init__.py controllers.py sensitivity.py)
foreach(f IN LISTS _py_sources)
  add_custom_command(OUTPUT ${_pkg}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/torsim/${f} ${_pkg}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/torsim/${f})
  list(APPEND _py_outputs ${_pkg}/${f})
endforeach()
add_custom_target(torsim_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(torsim_python torsim_python_files)
set(TORSIM_PYTHONPATH ${PROJECT_BINARY_DIR}/${TORSIM_PYTHON_DIR} PARENT_SCOPE)

install(TARGETS torsim_python LIBRARY DESTINATION ${TORSIM_PYTHON_DIR}/torsim)
list(TRANSFORM _py_sources PREPEND torsim/)
install(FILES ${_py_sources} DESTINATION ${TORSIM_PYTHON_DIR}/torsim)
