torsim_add_plugin(elasto-plastic KIND tangential SOURCES elasto_plastic.cpp limit_surface.cpp register.cpp)
