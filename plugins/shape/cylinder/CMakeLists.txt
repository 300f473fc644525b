torsim_add_plugin(cylinder KIND shape SOURCES register.cpp)
