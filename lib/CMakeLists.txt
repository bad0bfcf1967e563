# One static library per subsystem; the layer table of the README says who may use whom.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(data)
add_subdirectory(model)
add_subdirectory(eval)
add_subdirectory(train)
