torsim_add_plugin(paper KIND controller SOURCES paper_controller.cpp register.cpp)
