torsim_add_plugin(sphere KIND shape SOURCES register.cpp)
