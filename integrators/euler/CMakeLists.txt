torsim_add_plugin(euler KIND integrator SOURCES register.cpp)
