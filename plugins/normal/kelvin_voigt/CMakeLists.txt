torsim_add_plugin(kelvin-voigt KIND normal SOURCES register.cpp)
