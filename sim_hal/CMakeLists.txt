# sim_hal/: the HAL over an ODE world, the synthetic operator and the experiments' scenes.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_subdirectory(world)
add_subdirectory(operator)
add_subdirectory(devices)
add_subdirectory(network)
