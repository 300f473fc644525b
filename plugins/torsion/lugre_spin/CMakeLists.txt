torsim_add_plugin(lugre-spin KIND torsion SOURCES lugre_spin.cpp register.cpp)
