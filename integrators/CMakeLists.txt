# In-tree plugins: the engine's small-copy flags (TORSIM_SMALL_COPY_FLAGS, top level).
add_compile_options(${TORSIM_SMALL_COPY_FLAGS})
add_subdirectory(euler)
add_subdirectory(rk4)
add_subdirectory(dopri5)
add_subdirectory(rodas)
add_subdirectory(radau5)
