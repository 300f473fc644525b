set(git_cpp ${PROJECT_BINARY_DIR}/generated/git_commit.cpp)
add_custom_target(torsim_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${git_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${git_cpp}
  COMMENT "Recording the git commit")

# The viewer's page and script, embedded in the library (torsim view).
set(view_cpp ${PROJECT_BINARY_DIR}/generated/view_assets.cpp)
set(view_files ${CMAKE_CURRENT_SOURCE_DIR}/view/page.html ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.js)
add_custom_command(OUTPUT ${view_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${view_cpp} "-DNAMES=kViewPageHtml\;kViewerJs"
          "-DFILES=${CMAKE_CURRENT_SOURCE_DIR}/view/page.html\;${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.js"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${view_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the viewer's page")
# three.js: Debian's libjs-three, read when a page is written (inlined into it).
set(TORSIM_THREE_DIR /usr/share/javascript/three CACHE PATH "three.js (Debian's libjs-three)")
if(NOT EXISTS ${TORSIM_THREE_DIR}/three.min.js)
  message(WARNING "${TORSIM_THREE_DIR}/three.min.js not found: torsim view will refuse to write "
                  "pages (cmake/install-deps.sh installs libjs-three)")
endif()

# torsim_library(TARGET EXPORT_NAME INCLUDE_DIR SOURCES...): a versioned shared
# library torsim::EXPORT_NAME whose public headers are INCLUDE_DIR.
function(torsim_library target export include_dir)
  add_library(${target} SHARED ${ARGN})
  add_library(torsim::${export} ALIAS ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${target} EXPORT_NAME ${export}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${include_dir}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
endfunction()

# torsim::sdk (core/sdk): what a plugin links, and all it links: the model
# interfaces, parameters, the plugin macro, the kinematics helpers and the
# test kits. No HDF5, no yaml-cpp, no engine.
torsim_library(torsim_sdk sdk sdk/include sdk/src/sdk.cpp sdk/src/kinematics.cpp)
target_link_libraries(torsim_sdk PUBLIC Eigen3::Eigen Boost::headers PRIVATE torsim_warnings)

# torsim::core, the engine (for embedders): the hand's model (model/), the
# run (run/), configs (config/), the plugin registry (registry/) and the run
# file's declared variables (io/run_variables.cpp). No HDF5: a program that
# only lists plugins or loads configs does not load HDF5 and the ~30 libraries
# under it (libcurl's TLS and Kerberos stack: hundreds of page faults at
# start-up). Its public headers are engine/include.
torsim_library(torsim_core core engine/include
  model/hand_system.cpp
  model/contact_assembly.cpp
  model/model_forces.cpp
  model/constraint_solve.cpp
  model/friction_demand.cpp
  model/contact_geometry.cpp
  run/simulation.cpp
  run/stepper.cpp
  run/deferred_file.cpp
  config/config.cpp
  registry/registry.cpp
  io/run_variables.cpp
  ${git_cpp})
add_dependencies(torsim_core torsim_git_commit)
set(torsim_private_dirs ${CMAKE_CURRENT_SOURCE_DIR}/config ${CMAKE_CURRENT_SOURCE_DIR}/io
    ${CMAKE_CURRENT_SOURCE_DIR}/study ${CMAKE_CURRENT_SOURCE_DIR}/view)
target_include_directories(torsim_core PRIVATE ${torsim_private_dirs})
target_compile_definitions(torsim_core PUBLIC BOOST_DLL_USE_STD_FS)
set_property(SOURCE io/run_variables.cpp APPEND PROPERTY COMPILE_DEFINITIONS TORSIM_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(torsim_core
  PUBLIC torsim_sdk Eigen3::Eigen Boost::headers ${CMAKE_DL_LIBS}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads torsim_warnings)

# torsim_files, what reads and writes HDF5 (private to the tree, installed
# beside torsim::core): run and study files (io/), studies (study/) and the
# viewer (view/). Its headers are private: the CLI's commands, the Python
# module and the tests.
torsim_library(torsim_files files io
  io/run_writer.cpp
  io/h5_util.cpp
  io/study_file.cpp
  io/plane_deflate.cpp
  study/study.cpp
  study/sobol.cpp
  study/refine.cpp
  study/run_cache.cpp
  study/process_pool.cpp
  view/view.cpp
  view/video.cpp
  ${view_cpp})
target_include_directories(torsim_files PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/study> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/view>)
target_include_directories(torsim_files PRIVATE ${torsim_private_dirs})
set_property(SOURCE view/view.cpp APPEND PROPERTY COMPILE_DEFINITIONS TORSIM_THREE_DIR="${TORSIM_THREE_DIR}")
target_link_libraries(torsim_files
  PUBLIC torsim_core
  PRIVATE yaml-cpp hdf5::hdf5_cpp hdf5::hdf5_hl hdf5::hdf5 ZLIB::ZLIB nlohmann_json::nlohmann_json
          torsim_warnings)

# The engine's private headers and both libraries, for the in-tree programs
# (not installed).
add_library(torsim_engine_private INTERFACE)
target_include_directories(torsim_engine_private INTERFACE ${torsim_private_dirs})
target_link_libraries(torsim_engine_private INTERFACE torsim_core torsim_files)

# The CLI: `torsim` itself lists plugins, prints its help and runs `torsim
# run` with torsim::core alone; the commands that read or write files (study,
# merge, status, view) and the run's file are the module torsim_commands,
# which it loads (dlopen, through its RUNPATH) when one is named, or on a
# second thread while a run computes: only then are HDF5 and its libraries
# loaded.
add_library(torsim_commands MODULE app/commands.cpp)
set_target_properties(torsim_commands PROPERTIES PREFIX lib OUTPUT_NAME torsim_commands)
target_link_options(torsim_commands PRIVATE -Wl,-soname,libtorsim_commands.so)  # a module, named
target_link_libraries(torsim_commands PRIVATE torsim_engine_private Boost::program_options
                      nlohmann_json::nlohmann_json torsim_warnings)
# torsim new-plugin's templates (app/scaffold/*.in), embedded in the CLI.
set(scaffold_cpp ${PROJECT_BINARY_DIR}/generated/scaffold_templates.cpp)
set(scaffold_names kScaffoldCMakeLists kScaffoldRegister kScaffoldConfig kScaffoldReadme)
set(scaffold_files CMakeLists.txt.in register.cpp.in config.yaml.in README.md.in)
foreach(kind normal torsion tangential controller integrator shape)
  list(APPEND scaffold_names kScaffold_${kind}_hpp kScaffold_${kind}_cpp kScaffold_${kind}_test)
  list(APPEND scaffold_files ${kind}.hpp.in ${kind}.cpp.in ${kind}_test.cpp.in)
endforeach()
list(TRANSFORM scaffold_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/app/scaffold/)
string(REPLACE ";" "\\;" scaffold_names_arg "${scaffold_names}")
string(REPLACE ";" "\\;" scaffold_files_arg "${scaffold_files}")
add_custom_command(OUTPUT ${scaffold_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${scaffold_cpp} "-DNAMES=${scaffold_names_arg}"
          "-DFILES=${scaffold_files_arg}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${scaffold_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding torsim new-plugin's templates")
add_executable(torsim app/main.cpp app/run_command.cpp app/run_process.cpp app/new_plugin.cpp
               ${scaffold_cpp})
set_property(SOURCE app/new_plugin.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  TORSIM_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}" TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TORSIM_VERSION_MAJOR_MINOR="${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
target_include_directories(torsim PRIVATE ${torsim_private_dirs})
target_link_libraries(torsim PRIVATE torsim_core Boost::program_options nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS} torsim_warnings)
add_dependencies(torsim torsim_commands)

install(TARGETS torsim_core torsim_sdk torsim_warnings EXPORT torsimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS torsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS torsim_files LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS torsim_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY sdk/include/torsim engine/include/torsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
