# The HAL's simulated backends over the ODE world.
add_library(teleloco_sim_devices sim_arm.cpp)
target_link_libraries(teleloco_sim_devices PUBLIC teleloco_hal teleloco_sim_world PRIVATE teleloco_flags)
