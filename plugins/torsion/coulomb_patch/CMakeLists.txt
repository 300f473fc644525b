torsim_add_plugin(coulomb-patch KIND torsion SOURCES register.cpp)
