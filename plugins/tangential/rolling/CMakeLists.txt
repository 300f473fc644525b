torsim_add_plugin(rolling KIND tangential SOURCES register.cpp)
