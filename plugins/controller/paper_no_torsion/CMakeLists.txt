torsim_add_plugin(paper-no-torsion KIND controller SOURCES ../paper/paper_controller.cpp register.cpp)
