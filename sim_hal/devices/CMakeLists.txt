# The HAL's simulated backends over the ODE world, and the device side of each protocol.
add_library(teleloco_sim_devices sim_arm.cpp arm_server.cpp world_arm_plant.cpp)
target_link_libraries(teleloco_sim_devices PUBLIC teleloco_hal teleloco_wire teleloco_sim_world
                      PRIVATE teleloco_flags)
