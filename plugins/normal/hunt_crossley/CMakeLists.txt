torsim_add_plugin(hunt-crossley KIND normal SOURCES register.cpp)
