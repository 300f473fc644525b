find_package(benchmark REQUIRED)

add_executable(torsim_bench hand_bench.cpp)
target_compile_definitions(torsim_bench PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(torsim_bench PRIVATE ${PROJECT_SOURCE_DIR}/core/app)  # memory.hpp
target_link_libraries(torsim_bench PRIVATE torsim_engine_private benchmark::benchmark
                      torsim_warnings)
set_target_properties(torsim_bench PROPERTIES EXCLUDE_FROM_ALL ON)

# cmake --build build --target bench: builds and runs every benchmark.
add_custom_target(bench COMMAND torsim_bench --benchmark_counters_tabular=true
                  DEPENDS torsim_bench USES_TERMINAL)

# cmake --build build --target bench-study: study throughput with 1 and 2 workers.
add_custom_target(bench-study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_bench.sh $<TARGET_FILE:torsim>
                  DEPENDS torsim USES_TERMINAL)

# cmake --build build --target bench-study-1000: the 1,000-run study (issue 10's targets).
add_custom_target(bench-study-1000 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_bench_1000.sh $<TARGET_FILE:torsim>
                  DEPENDS torsim USES_TERMINAL)

# cmake --build build --target bench-python: torsim.run against `torsim run`, and
# a Python controller against the C++ one (docs/python.md).
if(TORSIM_PYTHON)
  add_custom_target(bench-python
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${TORSIM_PYTHONPATH}
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py $<TARGET_FILE:torsim>
            ${PROJECT_SOURCE_DIR}
    DEPENDS torsim torsim_python torsim_plugins USES_TERMINAL)
endif()

# cmake --build build --target bench-process: whole torsim processes (start-up,
# plugins, the paper run with radau5 at 1e-6) against issue 16's targets.
add_custom_target(bench-process
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/process_bench.py $<TARGET_FILE:torsim>
          ${PROJECT_SOURCE_DIR}
  DEPENDS torsim torsim_plugins USES_TERMINAL)

# cmake --build build --target bench-instructions: instruction counts (callgrind)
# of one right-hand side, one CLI output sample and the whole paper process,
# the figures that do not move with code placement (needs valgrind).
add_custom_target(bench-instructions
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/instructions_bench.py $<TARGET_FILE:torsim>
          $<TARGET_FILE:torsim_bench> ${PROJECT_SOURCE_DIR}
  DEPENDS torsim torsim_bench torsim_plugins USES_TERMINAL)
