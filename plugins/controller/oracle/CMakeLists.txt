torsim_add_plugin(oracle KIND controller SOURCES ../paper/paper_controller.cpp register.cpp)
