# hal/: the device interfaces (header-only, no dependencies) and the real backends.
add_library(teleloco_hal INTERFACE)
target_include_directories(teleloco_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(teleloco_hal_linux linux/realtime_clock.cpp)
target_include_directories(teleloco_hal_linux PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_hal_linux PUBLIC teleloco_hal PRIVATE teleloco_flags)
