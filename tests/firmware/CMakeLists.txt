# The teleloco program's text helpers, and the program itself run as a child process.
# nlohmann_json reads the string fields of the program's output (the tiny json_reader has none).
find_package(nlohmann_json 3 REQUIRED)
# In the cross build the tests run under the emulator, and so must the program they start.
set(emulator_definition "")
if(CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
  set(emulator_definition TELELOCO_EMULATOR="${emulator}")
endif()
teleloco_add_test(test_firmware
  SOURCES test_number_list.cpp test_json_writer.cpp test_model_command.cpp test_hqp_command.cpp
          test_sim_command.cpp test_relay_command.cpp
          run_program.cpp json_reader.cpp
  LIBS teleloco_cli_text nlohmann_json::nlohmann_json
  # The tests run the executable, so it must be built first.
  DEFINITIONS TELELOCO_EXECUTABLE="$<TARGET_FILE:teleloco>" ${emulator_definition} DEPENDS teleloco)

# The executive, the telemetry path (the SPSC ring across two threads, the CSV writer's thread)
# and the simulated link and clock.
teleloco_add_test(test_executive SOURCES test_executive.cpp test_telemetry.cpp test_teleop_pair.cpp test_link_supervisor.cpp
  LIBS teleloco_executive teleloco_sim_devices teleloco_hal_linux teleloco_urdf THREADED)

# The loop paced by the arm, against the arm emulator in real time (junk, duplicates, a closed
# port): alone, on the host (qemu-user does not keep 1 kHz).
teleloco_add_test(test_arm_paced_loop SOURCES test_arm_paced_loop.cpp LIBS teleloco_arm_rig
  PROPERTIES RUN_SERIAL TRUE LABELS host-only THREADED)

# `teleloco sim` end to end, in-process (determinism, allocation, the paper's comparisons). On the
# host only (host-only): 20 minutes of simulation under qemu; the aarch64 build's own check is
# tests/cross (the controller's numbers and the same seed's metrics, to 1e-9).
teleloco_add_test(test_sim_run SOURCES test_sim_run.cpp
  LIBS teleloco_sim_run nlohmann_json::nlohmann_json
  PROPERTIES LABELS host-only)

# The loop's timing in JSON and text.
teleloco_add_test(test_timing_report SOURCES test_timing_report.cpp LIBS teleloco_timing_report)

# Zero page faults in the ticks' steady state, with the deployed programs' real-time set-up. Alone:
# it locks its memory and runs on SCHED_FIFO.
teleloco_add_test(test_page_faults SOURCES test_page_faults.cpp
  LIBS teleloco_sim_run nlohmann_json::nlohmann_json PROPERTIES RUN_SERIAL TRUE LABELS host-only)

# The start-up configuration of the three deployed programs (config/hil, config/templates).
teleloco_add_test(test_program_config SOURCES test_program_config.cpp test_program_config_errors.cpp
  LIBS teleloco_program_config teleloco_urdf)
