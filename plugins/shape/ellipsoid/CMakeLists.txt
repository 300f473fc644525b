torsim_add_plugin(ellipsoid KIND shape SOURCES register.cpp)
