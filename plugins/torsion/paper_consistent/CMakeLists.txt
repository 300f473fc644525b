torsim_add_plugin(paper-consistent KIND torsion SOURCES ../paper/strain_torsion.cpp register.cpp)
