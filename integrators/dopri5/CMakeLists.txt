torsim_add_plugin(dopri5 KIND integrator SOURCES dopri5.cpp register.cpp)
