# hal/: the device interfaces (header-only, no dependencies) and the real backends.
add_library(teleloco_hal INTERFACE)
target_include_directories(teleloco_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The wire formats of docs/protocols.md and the socket helpers: shared by the real drivers and
# the emulated devices of sim_hal, so that both ends use one encoder and one decoder.
add_library(teleloco_wire STATIC linux/wire_bytes.cpp linux/arm_wire.cpp linux/socket.cpp
            linux/realtime_clock.cpp)
target_include_directories(teleloco_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_wire PUBLIC teleloco_hal PRIVATE teleloco_flags)

add_library(teleloco_hal_linux linux/udp_arm.cpp)
target_include_directories(teleloco_hal_linux PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_hal_linux PUBLIC teleloco_hal teleloco_wire PRIVATE teleloco_flags)
