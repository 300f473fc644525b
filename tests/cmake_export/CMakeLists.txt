# An out-of-tree consumer of an installed torsim: it builds a researcher's
# copy of plugins/template (TEMPLATE_DIR) and a program that drives the core
# library directly.
cmake_minimum_required(VERSION 3.22)
project(torsim_consumer LANGUAGES CXX)

find_package(torsim 0.1 CONFIG REQUIRED)
if(NOT TEMPLATE_DIR)
  message(FATAL_ERROR "pass -DTEMPLATE_DIR=<a copy of plugins/template>")
endif()
add_subdirectory(${TEMPLATE_DIR} template)

add_executable(consumer_run consumer_run.cpp)
target_link_libraries(consumer_run PRIVATE torsim::core)
set_target_properties(consumer_run PROPERTIES CXX_STANDARD 20)
