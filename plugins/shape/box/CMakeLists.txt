torsim_add_plugin(box KIND shape SOURCES register.cpp)
