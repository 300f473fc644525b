# A torsim plugin built out of tree against an installed torsim:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<torsim prefix> && cmake --build build
#   TORSIM_PLUGIN_PATH=$PWD/build torsim run configs/paper.yaml \
#       --set 'contact.torsion={plugin: template-spin}'
#   ... --set contact.tangential.plugin=template-slip      (a friction model)
#   ... --set 'contact.torsion={plugin: dahl-spin}'         (a model with its own state)
cmake_minimum_required(VERSION 3.22)
project(template_spin_plugin LANGUAGES CXX)

find_package(torsim 0.1 CONFIG REQUIRED)

torsim_add_plugin(template-spin KIND torsion SOURCES template_spin.cpp register.cpp)
torsim_add_plugin(template-slip KIND tangential SOURCES template_slip.cpp register_slip.cpp)
torsim_add_plugin(dahl-spin KIND torsion SOURCES dahl_spin.cpp register_dahl.cpp)

find_package(GTest)
if(GTest_FOUND)
  enable_testing()
  add_executable(template_spin_test template_spin_test.cpp template_spin.cpp)
  target_link_libraries(template_spin_test PRIVATE torsim::sdk GTest::gtest_main)
  add_test(NAME template_spin_test COMMAND template_spin_test)
  add_executable(template_slip_test template_slip_test.cpp template_slip.cpp)
  target_link_libraries(template_slip_test PRIVATE torsim::sdk GTest::gtest_main)
  add_test(NAME template_slip_test COMMAND template_slip_test)
  add_executable(dahl_spin_test dahl_spin_test.cpp dahl_spin.cpp)
  target_link_libraries(dahl_spin_test PRIVATE torsim::sdk GTest::gtest_main)
  add_test(NAME dahl_spin_test COMMAND dahl_spin_test)
endif()
