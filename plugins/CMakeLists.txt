add_subdirectory(normal/lumped_quadratic)
add_subdirectory(torsion/paper)
add_subdirectory(torsion/paper_consistent)
add_subdirectory(controller/paper)
