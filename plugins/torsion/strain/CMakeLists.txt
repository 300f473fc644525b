torsim_add_plugin_library(torsion-strain SOURCES strain_torsion.cpp register.cpp)
