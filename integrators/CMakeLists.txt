add_subdirectory(euler)
add_subdirectory(rk4)
add_subdirectory(dopri5)
add_subdirectory(rodas)
