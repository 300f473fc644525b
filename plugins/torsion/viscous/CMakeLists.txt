torsim_add_plugin(viscous KIND torsion SOURCES register.cpp)
