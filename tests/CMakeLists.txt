find_package(GTest REQUIRED)
include(GoogleTest)

add_library(torsim_test_support STATIC support/support.cpp)
target_include_directories(torsim_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(torsim_test_support PUBLIC TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(torsim_test_support PUBLIC torsim::core GTest::gtest torsim_warnings)

# torsim_add_test(NAME SOURCES...): one GoogleTest executable, its cases registered with ctest.
function(torsim_add_test NAME)
  add_executable(${NAME} ${ARGN})
  target_link_libraries(${NAME} PRIVATE torsim_test_support GTest::gtest_main torsim_warnings)
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(plugins/bad)

torsim_add_test(kinematics_test core/kinematics_test.cpp)
torsim_add_test(contact_geometry_test core/contact_geometry_test.cpp)
torsim_add_test(hand_system_test core/hand_system_test.cpp)
torsim_add_test(config_test core/config_test.cpp)
torsim_add_test(integrators_test core/integrators_test.cpp)
torsim_add_test(radau5_test integrators/radau5_test.cpp ${PROJECT_SOURCE_DIR}/integrators/radau5/radau5.cpp)
target_include_directories(radau5_test PRIVATE ${PROJECT_SOURCE_DIR}/integrators)
torsim_add_test(paper_scenario_test core/paper_scenario_test.cpp)
torsim_add_test(registry_test core/registry_test.cpp)
target_compile_definitions(registry_test PRIVATE TORSIM_BAD_PLUGIN_DIR="${TORSIM_BAD_PLUGIN_DIR}"
                           TORSIM_MISNAMED_PLUGIN_DIR="${TORSIM_MISNAMED_PLUGIN_DIR}"
                           TORSIM_DUPLICATE_PLUGIN_DIR="${TORSIM_DUPLICATE_PLUGIN_DIR}")
add_dependencies(registry_test torsim_bad_plugins)
torsim_add_test(non_finite_test core/non_finite_test.cpp)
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

# The Python module's tests (pytest from Debian's python3-pytest), one ctest
# entry per file so that they run in parallel.
if(TORSIM_PYTHON)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/pytest)  # pytest makes --basetemp, not its parent
  foreach(t run threads controller study docs)
    add_test(NAME python.module_${t}
      COMMAND ${DEBIAN_PYTHON} -m pytest -q -p no:cacheprovider
              --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest/${t}
              ${CMAKE_CURRENT_SOURCE_DIR}/python/module/test_python_${t}.py)
    set_tests_properties(python.module_${t} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${TORSIM_PYTHONPATH};TORSIM=$<TARGET_FILE:torsim>;TORSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};TORSIM_BAD_PLUGIN_DIR=${TORSIM_BAD_PLUGIN_DIR};TORSIM_CRASHING_PLUGIN_DIR=${TORSIM_CRASHING_PLUGIN_DIR}")
  endforeach()
endif()

torsim_add_test(lumped_quadratic_test plugins/lumped_quadratic_test.cpp)
torsim_add_test(strain_torsion_test plugins/strain_torsion_test.cpp)
torsim_add_test(paper_controller_test plugins/paper_controller_test.cpp)
torsim_add_test(elasto_plastic_test plugins/elasto_plastic_test.cpp)
torsim_add_test(slip_test core/slip_test.cpp)

add_test(NAME sdk.out_of_tree_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sdk.out_of_tree_plugin PROPERTIES TIMEOUT 600)

add_test(NAME python.rolling_unchanged
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_rolling_unchanged.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} "${CMAKE_BUILD_TYPE}")
set_tests_properties(python.rolling_unchanged PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

add_test(NAME python.run_signals
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_run_signals.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.run_signals PROPERTIES TIMEOUT 120)

add_test(NAME python.output_targets
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_output_targets.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME python.crash_message
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_crash_message.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}
          ${TORSIM_CRASHING_PLUGIN_DIR} "${TORSIM_SANITIZE}")
set_tests_properties(python.crash_message PROPERTIES SKIP_RETURN_CODE 77)

add_test(NAME python.crash_containment
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_crash_containment.py
          $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}
          ${TORSIM_CRASHING_PLUGIN_DIR} "${TORSIM_SANITIZE}")
set_tests_properties(python.crash_containment PROPERTIES TIMEOUT 300)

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

torsim_add_test(study_test core/study_test.cpp)
foreach(mode jobs resume interrupt terminate shards merge_checks set output cache failing opens)
  add_test(NAME python.study_${mode}
    COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_study.py ${mode}
            $<TARGET_FILE:torsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.study_${mode} PROPERTIES TIMEOUT 600)
endforeach()

# A real single-node Slurm cluster started and stopped by the test (label slurm;
# skipped, with the reason, where slurm-wlm/munge are missing or cannot start).
add_test(NAME slurm.submit_cancel_resume_merge
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(slurm.submit_cancel_resume_merge PROPERTIES TIMEOUT 600 LABELS slurm
                     SKIP_RETURN_CODE 77 RUN_SERIAL ON)

add_test(NAME elf.no_library_from_the_working_directory
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/elf/runpath_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(elf.no_library_from_the_working_directory PROPERTIES TIMEOUT 300)
