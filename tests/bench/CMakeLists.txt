# Google Benchmark programs: each prints per-call medians and tails and, where a peer library
# from Debian does the same work, the ratio. Run them by hand or from .ci/run; they never fail
# on a figure.
find_package(benchmark REQUIRED)

if(NOT CMAKE_CROSSCOMPILING)
  add_executable(bench_model bench_model.cpp)
  target_link_libraries(bench_model PRIVATE teleloco_urdf teleloco_hqp teleloco_kdl_reference teleloco_source_dir
                        benchmark::benchmark teleloco_flags)
endif()

# The link's datagram: the codec with its authentication tag, and the tag alone.
add_executable(bench_link bench_link.cpp)
target_link_libraries(bench_link PRIVATE teleloco_wire PkgConfig::SODIUM benchmark::benchmark teleloco_flags)

add_executable(bench_hqp bench_hqp.cpp)
target_link_libraries(bench_hqp PRIVATE teleloco_hqp_scenarios teleloco_source_dir benchmark::benchmark
                      teleloco_flags)

# The simulation's real-time factor and the executive's per-tick time (host only: ODE).
if(NOT TELELOCO_CONTROL_ONLY)
  # The arm protocol over loopback: the driver's per-tick cost and the round trip.
  add_executable(bench_arm_link bench_arm_link.cpp)
  target_link_libraries(bench_arm_link PRIVATE teleloco_arm_rig benchmark::benchmark
                        teleloco_flags)
  # The CiA 402 base driver's per-cycle cost and the bus loads.
  add_executable(bench_base_can bench_base_can.cpp)
  target_link_libraries(bench_base_can PRIVATE teleloco_hal_linux teleloco_sim_devices benchmark::benchmark
                        teleloco_flags)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE teleloco_sim_run teleloco_source_dir benchmark::benchmark teleloco_flags)
endif()
