# hal/: the device interfaces (header-only, no dependencies) and the real backends.
add_library(teleloco_hal INTERFACE)
target_include_directories(teleloco_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# The link's authentication (docs/protocols.md §4.7); GLOBAL: its tests and benchmark link it too.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)

# The wire formats of docs/protocols.md and the socket helpers: shared by the real drivers and
# the emulated devices of sim_hal, so that both ends use one encoder and one decoder.
add_library(teleloco_wire STATIC linux/wire_bytes.cpp linux/wire_frame.cpp linux/arm_wire.cpp
            linux/link_wire.cpp linux/canopen.cpp linux/udp_can_wire.cpp linux/socket.cpp
            linux/realtime_clock.cpp)
target_include_directories(teleloco_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_wire PUBLIC teleloco_hal PRIVATE PkgConfig::SODIUM teleloco_flags)

# The evdev event processing is pure: its own library, tested on the host from recorded events.
add_library(teleloco_evdev_events STATIC linux/evdev_events.cpp)
target_include_directories(teleloco_evdev_events PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_evdev_events PUBLIC teleloco_hal PRIVATE teleloco_flags)

# GLOBAL: the uinput devices of sim_hal and the hil tests link it too.
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET GLOBAL libevdev)
add_library(teleloco_hal_linux linux/udp_arm.cpp linux/udp_link.cpp linux/link_key.cpp linux/cia402_base.cpp linux/socketcan.cpp
            linux/udp_can.cpp linux/can_transports.cpp linux/evdev_device.cpp linux/evdev_input.cpp linux/realtime_setup.cpp)
target_include_directories(teleloco_hal_linux PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_hal_linux PUBLIC teleloco_hal teleloco_wire teleloco_evdev_events
                      PkgConfig::LIBEVDEV Threads::Threads PRIVATE PkgConfig::SODIUM teleloco_flags)
