find_package(GTest REQUIRED)
include(GoogleTest)

add_library(torsim_test_support STATIC support/support.cpp)
target_include_directories(torsim_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(torsim_test_support PUBLIC TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(torsim_test_support PUBLIC torsim_engine_private GTest::gtest torsim_warnings)

# torsim_add_test(NAME SOURCES...): one GoogleTest executable, its cases registered with ctest.
function(torsim_add_test NAME)
  add_executable(${NAME} ${ARGN})
  target_link_libraries(${NAME} PRIVATE torsim_test_support GTest::gtest_main torsim_warnings)
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(plugins/bad)

torsim_add_test(kinematics_test sdk/kinematics_test.cpp)
torsim_add_test(memory_test app/memory_test.cpp)
target_include_directories(memory_test PRIVATE ${PROJECT_SOURCE_DIR}/core/app)
torsim_add_test(contact_geometry_test model/contact_geometry_test.cpp)
torsim_add_test(kernels_test model/kernels_test.cpp)
torsim_add_test(hand_system_test model/hand_system_test.cpp)
torsim_add_test(config_test config/config_test.cpp)
target_link_libraries(config_test PRIVATE yaml-cpp)
torsim_add_test(integrators_test sdk/integrators_test.cpp)
torsim_add_test(radau5_test integrators/radau5_test.cpp ${PROJECT_SOURCE_DIR}/integrators/radau5/radau5.cpp)
target_include_directories(radau5_test PRIVATE ${PROJECT_SOURCE_DIR}/integrators)
torsim_add_test(shifted_lu_test integrators/shifted_lu_test.cpp)
target_include_directories(shifted_lu_test PRIVATE ${PROJECT_SOURCE_DIR}/integrators)
torsim_add_test(paper_scenario_test run/paper_scenario_test.cpp)
torsim_add_test(simulation_test run/simulation_test.cpp)
torsim_add_test(stepper_test run/stepper_test.cpp)
torsim_add_test(convergence_test run/convergence_test.cpp)
torsim_add_test(registry_test registry/registry_test.cpp)
target_compile_definitions(registry_test PRIVATE TORSIM_BAD_PLUGIN_DIR="${TORSIM_BAD_PLUGIN_DIR}"
                           TORSIM_MISNAMED_PLUGIN_DIR="${TORSIM_MISNAMED_PLUGIN_DIR}"
                           TORSIM_DUPLICATE_PLUGIN_DIR="${TORSIM_DUPLICATE_PLUGIN_DIR}"
                           TORSIM_CXX23_PLUGIN_DIR="${TORSIM_CXX23_PLUGIN_DIR}")
add_dependencies(registry_test torsim_bad_plugins)
torsim_add_test(non_finite_test model/non_finite_test.cpp)
target_compile_definitions(non_finite_test PRIVATE TORSIM_CRASHING_PLUGIN_DIR="${TORSIM_CRASHING_PLUGIN_DIR}")
add_dependencies(non_finite_test torsim_bad_plugins)

find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME python.run_file_opens
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_run_file.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR}/configs/paper.yaml ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.run_file_opens PROPERTIES TIMEOUT 300)

# torsim view in headless Chromium (started and stopped by the test).
add_test(NAME python.view
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_view.py $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.view PROPERTIES TIMEOUT 300)
# torsim view --video: filmed in headless Chromium, encoded by ffmpeg, checked with ffprobe.
add_test(NAME python.view_video
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_video.py $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.view_video PROPERTIES TIMEOUT 300)

# The Python module's tests (pytest from Debian's python3-pytest), one ctest
# entry per file so that they run in parallel.
if(TORSIM_PYTHON)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/pytest)  # pytest makes --basetemp, not its parent
  foreach(t run threads controller study docs simulation sensitivity refine)
    add_test(NAME python.module_${t}
      COMMAND ${DEBIAN_PYTHON} -m pytest -q -p no:cacheprovider
              --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest/${t}
              ${CMAKE_CURRENT_SOURCE_DIR}/python/module/test_python_${t}.py)
    set_tests_properties(python.module_${t} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${TORSIM_PYTHONPATH};TORSIM=$<TARGET_FILE:torsim>;TORSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};TORSIM_BAD_PLUGIN_DIR=${TORSIM_BAD_PLUGIN_DIR};TORSIM_CRASHING_PLUGIN_DIR=${TORSIM_CRASHING_PLUGIN_DIR};TORSIM_REGION_PLUGIN_DIR=${TORSIM_REGION_PLUGIN_DIR}")
  endforeach()
  # Its tests time threads against each other on the machine's two cores (the
  # caller's Python ticking while a run computes, two runs overlapping): with
  # another test on the other core the caller has none to tick on (CI: 194
  # ticks in 0.78 s against the 196 asked).
  set_tests_properties(python.module_threads PROPERTIES RUN_SERIAL TRUE)
endif()

# The docs' generated sections (docs/config.md's keys, docs/file-format.md's
# dimensions, variables, attributes and status codes), from the code's tables.
add_executable(write_docs io/write_docs.cpp)
target_link_libraries(write_docs PRIVATE torsim_engine_private torsim_warnings)
add_custom_target(docs COMMAND write_docs ${PROJECT_SOURCE_DIR}
  COMMENT "Writing the docs' generated sections from the config schema and the output tables")
torsim_add_test(file_format_test io/file_format_test.cpp)
torsim_add_test(plane_deflate_test io/plane_deflate_test.cpp)
target_link_libraries(plane_deflate_test PRIVATE ZLIB::ZLIB)
torsim_add_test(run_stream_test io/run_stream_test.cpp)
target_link_libraries(run_stream_test PRIVATE hdf5::hdf5_cpp hdf5::hdf5_hl hdf5::hdf5)

# The test kit (core/sdk/include/torsim/testing): its recorded paper trajectory
# is regenerated by `cmake --build build --target kit-trajectory`.
add_executable(record_paper_trajectory sdk/testing/record_paper_trajectory.cpp
               sdk/testing/paper_trajectory_recorder.cpp)
target_link_libraries(record_paper_trajectory PRIVATE torsim_test_support torsim_warnings)
add_custom_target(kit-trajectory
  COMMAND record_paper_trajectory ${PROJECT_SOURCE_DIR}/core/sdk/include/torsim/testing/paper_trajectory_data.inc
  COMMENT "Recording the paper trajectory for the test kit")
torsim_add_test(paper_trajectory_test sdk/testing/paper_trajectory_test.cpp
                sdk/testing/paper_trajectory_recorder.cpp)
torsim_add_test(kit_test sdk/testing/kit_test.cpp)

torsim_add_test(lumped_quadratic_test plugins/lumped_quadratic_test.cpp)
torsim_add_test(strain_torsion_test plugins/strain_torsion_test.cpp)
torsim_add_test(paper_controller_test plugins/paper_controller_test.cpp)
torsim_add_test(elasto_plastic_test plugins/elasto_plastic_test.cpp)
torsim_add_test(limit_surface_test plugins/limit_surface_test.cpp
                ${PROJECT_SOURCE_DIR}/plugins/tangential/elasto_plastic/limit_surface.cpp)
target_include_directories(limit_surface_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/tangential/elasto_plastic)
torsim_add_test(slip_test model/slip_test.cpp)

add_test(NAME sdk.out_of_tree_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sdk.out_of_tree_plugin PROPERTIES TIMEOUT 600)
add_test(NAME sdk.new_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/new_plugin.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sdk.new_plugin PROPERTIES TIMEOUT 600)

add_test(NAME python.rolling_unchanged
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_rolling_unchanged.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} "${CMAKE_BUILD_TYPE}")
set_tests_properties(python.rolling_unchanged PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
# The stiff fast path (radau5, rtol 1e-3; issue 16): every variable, bit for bit.
add_test(NAME python.radau5_paper_unchanged
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_rolling_unchanged.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} "${CMAKE_BUILD_TYPE}"
          paper_radau5_sha256.json "${CMAKE_CXX_COMPILER_ID}")
set_tests_properties(python.radau5_paper_unchanged PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

add_test(NAME python.run_signals
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_run_signals.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.run_signals PROPERTIES TIMEOUT 120)

# The Debian package made, unpacked and used (tests/package/run.sh).
add_test(NAME package.unpacked_and_used
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/run.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(package.unpacked_and_used PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

add_test(NAME python.stiffness_hint
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_stiffness_hint.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.stiffness_hint PROPERTIES TIMEOUT 300)

add_test(NAME python.output_targets
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_output_targets.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})

# The scripts that drive torsim with the fault plugins (faulty, segfault-evaluate):
# tests/python/test_<script>.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR SANITIZERS.
function(torsim_fault_test NAME SCRIPT TIMEOUT)
  add_test(NAME python.${NAME}
    COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${SCRIPT}.py
            $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}
            ${TORSIM_CRASHING_PLUGIN_DIR} "${TORSIM_SANITIZE}")
  set_tests_properties(python.${NAME} PROPERTIES TIMEOUT ${TIMEOUT} SKIP_RETURN_CODE 77)
endfunction()
torsim_fault_test(crash_message crash_message 120)
torsim_fault_test(crash_containment crash_containment 300)
torsim_fault_test(second_signal second_signal 120)
torsim_fault_test(limits limits 300)
torsim_fault_test(plugin_path_in_studies study_plugin_path 120)  # (not python.study_*: the TSan stage runs those without the fault plugins)
torsim_fault_test(contained_run contained_run 300)  # (not python.run_*, for the same reason)

add_test(NAME python.bad_library
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bad_library.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}
          ${TORSIM_CRASH_AT_LOAD_DIR} $<TARGET_FILE_DIR:torsim-plugin-torsion-viscous>)

add_test(NAME python.full_disk
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_full_disk.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.full_disk PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL ON)

add_test(NAME python.plugins_json
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_plugins_json.py $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${TORSIM_CRASHING_PLUGIN_DIR})
torsim_add_test(model_library_test plugins/model_library_test.cpp)
torsim_add_test(shapes_test plugins/shapes_test.cpp)

torsim_add_test(study_test study/study_test.cpp)
foreach(mode jobs resume interrupt terminate shards merge_checks set output cache failing opens identity)
  add_test(NAME python.study_${mode}
    COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_study.py ${mode}
            $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.study_${mode} PROPERTIES TIMEOUT 600)
endforeach()

add_test(NAME slurm.submit_checks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/submit_checks.sh $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})

# A real single-node Slurm cluster started and stopped by the test (label slurm;
# skipped, with the reason, where slurm-wlm/munge are missing or cannot start).
add_test(NAME slurm.submit_cancel_resume_merge
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${TORSIM_REGION_PLUGIN_DIR})
set_tests_properties(slurm.submit_cancel_resume_merge PROPERTIES TIMEOUT 600 LABELS slurm
                     SKIP_RETURN_CODE 77 RUN_SERIAL ON)

add_test(NAME elf.no_library_from_the_working_directory
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/elf/runpath_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(elf.no_library_from_the_working_directory PROPERTIES TIMEOUT 300)
add_test(NAME elf.start_without_hdf5
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/elf/startup_libraries_test.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/configs/paper.yaml)
set_tests_properties(elf.start_without_hdf5 PROPERTIES TIMEOUT 120)
# The plugin kinds follow their one table (torsim/plugin_kinds.hpp); the kit's
# dispatch must name every kind (-Werror=switch).
torsim_add_test(plugin_kinds_test sdk/plugin_kinds_test.cpp)
string(REPLACE ";" "\\;" _torsim_kinds_define "${TORSIM_PLUGIN_KINDS}")
target_compile_definitions(plugin_kinds_test PRIVATE "TORSIM_CMAKE_PLUGIN_KINDS=\"${_torsim_kinds_define}\"")
target_compile_options(plugin_kinds_test PRIVATE -Werror=switch)

# The soak (issue 35): 5,000 runs with ~1 % each of segfaults, hangs and
# leaks, the study's parent SIGKILLed and resumed 3 times; not in the README's
# test command (.ci/run runs it as a stage): cmake --build build --target soak
add_custom_target(soak
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/soak/soak.py $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${TORSIM_CRASHING_PLUGIN_DIR}
  DEPENDS torsim torsim_plugins torsim-plugin-torsion-faulty
  USES_TERMINAL
  COMMENT "Soak: 5,000 study runs with faults and SIGKILLs of the parent")
