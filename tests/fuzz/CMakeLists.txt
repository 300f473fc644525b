# libFuzzer targets: each reads one kind of user input from bytes (deflate_fuzz:
# the bytes a study stores, through its encoder and back), and must
# never crash, hang or exhaust memory on any of them (a torsim::Error is the
# answer to bad input). Seeds: the shipped configs, studies and parts written
# by fuzz_part_seed. Run them with tests/fuzz/run.sh BUILD_DIR SECONDS.
foreach(name config_fuzz study_fuzz part_fuzz deflate_fuzz)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE torsim_engine_private)
  target_compile_definitions(${name} PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(deflate_fuzz PRIVATE ZLIB::ZLIB)
add_executable(fuzz_part_seed part_seed.cpp)
target_link_libraries(fuzz_part_seed PRIVATE torsim_engine_private)
target_compile_definitions(fuzz_part_seed PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
