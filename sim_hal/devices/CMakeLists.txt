# The HAL's simulated backends over the ODE world, and the device side of each protocol.
# libevdev (PkgConfig::LIBEVDEV, found once in hal/) for the uinput devices.
add_library(teleloco_sim_devices arm_plant.cpp sim_arm.cpp arm_server.cpp world_arm_plant.cpp memory_can_bus.cpp cia402_drives.cpp
            uinput_devices.cpp)
target_link_libraries(teleloco_sim_devices PUBLIC teleloco_hal teleloco_wire teleloco_evdev_events teleloco_sim_world
                      PRIVATE teleloco_flags PkgConfig::LIBEVDEV)
