torsim_add_plugin(radau5 KIND integrator SOURCES radau5.cpp register.cpp)
