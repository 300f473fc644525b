torsim_add_plugin_library(controller-paper-law SOURCES paper_controller.cpp register.cpp)
