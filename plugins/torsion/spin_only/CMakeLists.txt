torsim_add_plugin(spin-only KIND torsion SOURCES ../paper/strain_torsion.cpp register.cpp)
