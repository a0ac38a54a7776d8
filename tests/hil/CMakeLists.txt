# Hardware-in-the-loop tests: real kernel facilities (SocketCAN on vcan0, uinput, netem, veth)
# that the project's machines lack. Labelled 'hil': the host presets exclude them and
# toolchain/hil/run_hil_tests.sh runs them in the qemu guest; with vcan0 up, run them directly
# with 'ctest --test-dir build/default -L hil' (docs/hil.md).
teleloco_add_test(test_socketcan_hil SOURCES test_socketcan_hil.cpp LIBS teleloco_hal_linux
                  PROPERTIES LABELS hil)
teleloco_add_test(test_cia402_base_hil SOURCES test_cia402_base_hil.cpp
                  LIBS teleloco_hal_linux teleloco_sim_devices PROPERTIES LABELS hil THREADED)
teleloco_add_test(test_udp_arm_hil SOURCES test_udp_arm_hil.cpp LIBS teleloco_arm_rig
                  PROPERTIES LABELS hil)
teleloco_add_test(test_uinput_devices_hil SOURCES test_uinput_devices_hil.cpp
                  LIBS teleloco_sim_devices PkgConfig::LIBEVDEV PROPERTIES LABELS hil)
teleloco_add_test(test_evdev_input_hil SOURCES test_evdev_input_hil.cpp
                  LIBS teleloco_hal_linux teleloco_sim_devices PROPERTIES LABELS hil THREADED)

# The three programs end to end (toolchain/hil-run.sh): world, robot and station over the arm
# protocol, CiA 402 on vcan0, uinput and the UDP link, on short variants of both experiments, at
# a twentieth of real time (the emulated guest cannot keep 1 kHz in three processes: at a tenth
# the arms lost up to half their commands and the wrists shook; docs/hil.md), each compared with
# teleloco sim on the same trial. The last field is the label: `hil-rt` runs in the guest that
# boots Debian's PREEMPT_RT kernel (toolchain/hil/run_hil_tests.sh), where the robot and the
# station must start with realtime.policy required: SCHED_FIFO and locked memory, no best-effort.
set(hil_run_variants
  "target-selection\;mouse\;--target-seconds 8\;hil"
  "target-selection\;arm\;--target-seconds 8\;hil-rt"
  "path-tracking\;arm\;--approach-scale 0.05 --path-turns 0.25\;hil"
  "path-tracking\;mouse\;--approach-scale 0.05 --path-turns 0.25\;hil")
if(TELELOCO_INSTRUMENTED)
  set(hil_run_variants "")  # three programs at -O1 under a sanitizer are not the deployed timing
endif()
foreach(variant IN LISTS hil_run_variants)
  list(GET variant 0 experiment)
  list(GET variant 1 interface)
  list(GET variant 2 world_args)
  list(GET variant 3 label)
  set(name "HilRun.${experiment}.${interface}")
  set(realtime "")
  if(label STREQUAL "hil-rt")
    set(name "HilRtRun.${experiment}.${interface}")
    set(realtime HIL_REALTIME=required)
  endif()
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -E env TELELOCO=$<TARGET_FILE:teleloco> HIL_TIME_SCALE=0.05
                   "HIL_WORLD_ARGS=${world_args}" HIL_TIMEOUT=500 ${realtime}
                   bash ${PROJECT_SOURCE_DIR}/toolchain/hil-run.sh ${experiment} ${interface}
                   ${CMAKE_BINARY_DIR}/hil-run/${experiment}-${interface})
  set_tests_properties(${name} PROPERTIES LABELS ${label} RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# The robot and the station as two programs in two network namespaces joined by a veth pair, the
# link through `teleloco relay` (loss, delay, jitter), on the arm interface's manipulation path:
# CAN over UDP, no uinput, a station without keys, at time scale 1 (docs/hil.md). This host can
# run it (as root); it skips (77) where it cannot. Not in a sanitizer build: three 1 kHz loops at -O1 under a sanitizer are not the deployed
# programs' timing.
if(NOT TELELOCO_INSTRUMENTED)
  # An attacker namespace on the robot's network sends forged link Commands through the run
  # (HOST_NETNS_ATTACK=1, tests/hil/link_attacker.py): the run must pass as without them, every one dropped.
  add_test(NAME HostNetnsRun.path-tracking.arm
           COMMAND ${CMAKE_COMMAND} -E env TELELOCO=$<TARGET_FILE:teleloco> HOST_NETNS_ATTACK=1
                   bash ${PROJECT_SOURCE_DIR}/tests/hil/host_netns_run.sh ${CMAKE_BINARY_DIR}/host-netns-run)
  set_tests_properties(HostNetnsRun.path-tracking.arm PROPERTIES RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77
                       LABELS host-only)
  # The same set-up, the world (every device at once) stopped for 100 ms mid-draw: the robot
  # releases the follower to its own holding on the first state after, and the tip stays put
  # (toolchain/hil/fault_table.py --check stall-world). Before the release the robot answered
  # the states after the stall with torques computed for the pose before it.
  add_test(NAME HostNetnsRun.world-stall.arm
           COMMAND ${CMAKE_COMMAND} -E env TELELOCO=$<TARGET_FILE:teleloco> HIL_FAULT=stall-world HIL_FAULT_AT=3
                   HIL_FAULT_FOR=3 HIL_STALL_MS=100
                   bash ${PROJECT_SOURCE_DIR}/tests/hil/host_netns_run.sh ${CMAKE_BINARY_DIR}/host-netns-stall)
  set_tests_properties(HostNetnsRun.world-stall.arm PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 SKIP_RETURN_CODE 77
                       LABELS host-only)
  # Recovery without a restart (issue 22 §4): the same stall, then, 3 s on, the operator's engage
  # (SIGUSR1 to the keyless station): the robot recovers the arm (torque control again), re-takes
  # the follower and is live again within 1 s of the engage reaching it; nothing is restarted.
  add_test(NAME HostNetnsRun.world-stall-recover.arm
           COMMAND ${CMAKE_COMMAND} -E env TELELOCO=$<TARGET_FILE:teleloco> HIL_FAULT=stall-world HIL_FAULT_AT=3
                   HIL_FAULT_FOR=6 HIL_STALL_MS=100 HIL_ENGAGE_AFTER=3
                   bash ${PROJECT_SOURCE_DIR}/tests/hil/host_netns_run.sh ${CMAKE_BINARY_DIR}/host-netns-recover)
  set_tests_properties(HostNetnsRun.world-stall-recover.arm PROPERTIES RUN_SERIAL TRUE TIMEOUT 300
                       SKIP_RETURN_CODE 77 LABELS host-only)
endif()
