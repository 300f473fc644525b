torsim_add_plugin(lumped-quadratic KIND normal SOURCES lumped_quadratic.cpp register.cpp)
