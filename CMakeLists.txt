cmake_minimum_required(VERSION 3.22)
project(torsim VERSION 0.1.0 DESCRIPTION "Soft-fingered hands with torsional fingertips"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
# The build tree has the install's layout (bin/, <libdir>/, <libdir>/torsim/plugins),
# so that one $ORIGIN-relative RUNPATH serves both: no absolute build path, and
# no empty entry (CMake pads a build RPATH it will rewrite at install with ':',
# an empty entry that makes the loader search the working directory).
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(TORSIM_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/torsim/plugins)
set(TORSIM_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/torsim/plugins)
file(RELATIVE_PATH _torsim_bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/${_torsim_bin_to_lib}")
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)

option(TORSIM_BUILD_TESTS "Build the test suite" ON)

option(TORSIM_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# -DTORSIM_FUZZ=ON with CMAKE_CXX_COMPILER=clang++ (Debian's clang): the libFuzzer
# targets of tests/fuzz (config loader, study loader, part reader), everything
# instrumented for coverage; TORSIM_SANITIZE defaults to address,undefined then,
# so that one build serves the sanitized test suite and the fuzzers
# (cmake/sanitizers.sh). tests/fuzz/run.sh runs the fuzzers.
option(TORSIM_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(TORSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TORSIM_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT TORSIM_SANITIZE)
    set(TORSIM_SANITIZE address,undefined CACHE STRING "" FORCE)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# -DTORSIM_SANITIZE=address,undefined (or thread): every target of this build
# is compiled and linked with those sanitizers (a build of its own, e.g. build-asan/).
set(TORSIM_SANITIZE "" CACHE STRING "sanitizers for every target (address,undefined | thread)")
if(TORSIM_SANITIZE)
  add_compile_options(-fsanitize=${TORSIM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${TORSIM_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX HL)
find_package(nlohmann_json 3 REQUIRED)  # plugins --json, the plugins attribute
find_package(ZLIB REQUIRED)  # the study workers deflate their rows themselves
find_package(Threads REQUIRED)  # torsim run loads its file module on a second thread

# Warnings for project code only.
add_library(torsim_warnings INTERFACE)
target_compile_options(torsim_warnings INTERFACE -Wall -Wextra)

# The plugin kinds, from the one table that declares them (torsim/plugin_kinds.hpp):
# torsim_add_plugin(KIND ...) takes these, and the installed package says them.
file(READ core/sdk/include/torsim/plugin_kinds.hpp _torsim_kinds_text)
string(REGEX MATCHALL "\n  X\\([A-Za-z]+, [a-z]+," _torsim_kind_rows "${_torsim_kinds_text}")
set(TORSIM_PLUGIN_KINDS)
foreach(_row IN LISTS _torsim_kind_rows)
  string(REGEX REPLACE "^\n  X\\([A-Za-z]+, ([a-z]+),$" "\\1" _kind "${_row}")
  list(APPEND TORSIM_PLUGIN_KINDS ${_kind})
endforeach()
if(NOT TORSIM_PLUGIN_KINDS)
  message(FATAL_ERROR "no plugin kinds read from core/sdk/include/torsim/plugin_kinds.hpp")
endif()
include(cmake/TorsimPlugin.cmake)

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(integrators)
# The Python module (pybind11): python/, docs/python.md.
option(TORSIM_PYTHON "Build the Python module torsim (pybind11)" ON)
if(TORSIM_PYTHON)
  add_subdirectory(python)
endif()
get_property(_torsim_plugins GLOBAL PROPERTY TORSIM_IN_TREE_PLUGINS)
add_custom_target(torsim_plugins DEPENDS ${_torsim_plugins})  # every plugin torsim ships

if(TORSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TORSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(TORSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The shipped configs and studies, so an installed torsim runs the paper
# scenario: <prefix>/share/torsim/{configs,studies} (their relative base:
# paths hold there as in the source tree).
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/torsim/configs FILES_MATCHING PATTERN "*.yaml")
# The references generated from the code's tables (config keys, study keys, the
# files), and the model as implemented: <prefix>/share/doc/torsim.
install(FILES docs/config.md docs/study.md docs/file-format.md docs/model.md docs/writing-plugins.md
        docs/python.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/torsim/studies FILES_MATCHING PATTERN "*.yaml")

# Package config for out-of-tree plugins: find_package(torsim CONFIG).
include(CMakePackageConfigHelpers)
install(EXPORT torsimTargets NAMESPACE torsim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/torsim)
# The SDK API version, read from the one place it is written.
file(STRINGS core/sdk/include/torsim/plugin.hpp _api REGEX "^#define TORSIM_SDK_API_VERSION [0-9]+$")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" TORSIM_SDK_API_VERSION "${_api}")
configure_package_config_file(cmake/torsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/torsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/torsim)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/torsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/torsimConfig.cmake ${PROJECT_BINARY_DIR}/torsimConfigVersion.cmake
  cmake/TorsimPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/torsim)

# The Debian package: cmake --build build --target package (cmake/Package.cmake).
include(cmake/Package.cmake)
