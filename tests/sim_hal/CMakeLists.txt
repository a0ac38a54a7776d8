add_subdirectory(world)
add_subdirectory(operator)
add_subdirectory(network)
add_subdirectory(devices)
