# A deterministic, seeded UDP impairment relay on loopback (delay, jitter, loss, bursts,
# duplicates) for protocol tests and hardware-in-the-loop runs; this machine has no netem.
find_package(Threads REQUIRED)
add_library(teleloco_sim_network STATIC udp_impairment_relay.cpp)
target_include_directories(teleloco_sim_network PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_sim_network
  PUBLIC teleloco_hal teleloco_wire Threads::Threads
  PRIVATE teleloco_flags)
