torsim_add_plugin(rodas KIND integrator SOURCES rodas.cpp register.cpp)
