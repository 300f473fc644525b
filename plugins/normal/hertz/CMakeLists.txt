torsim_add_plugin(hertz KIND normal SOURCES register.cpp)
