torsim_add_plugin(none KIND torsion SOURCES register.cpp)
