torsim_add_plugin(rk4 KIND integrator SOURCES register.cpp)
