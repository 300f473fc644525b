torsim_add_plugin(paper KIND torsion SOURCES strain_torsion.cpp register.cpp)
