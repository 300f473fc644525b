add_subdirectory(normal/lumped_quadratic)
add_subdirectory(normal/hertz)
add_subdirectory(normal/hunt_crossley)
add_subdirectory(normal/kelvin_voigt)
add_subdirectory(torsion/strain)            # paper, paper-consistent, spin-only: one library
add_subdirectory(torsion/viscous)
add_subdirectory(torsion/coulomb_patch)
add_subdirectory(torsion/lugre_spin)
add_subdirectory(torsion/none)
add_subdirectory(tangential/rolling)
add_subdirectory(tangential/elasto_plastic)
add_subdirectory(controller/paper_law)       # paper, paper-no-torsion, oracle: one library
