# firmware/: the teleloco program. Each subcommand lives in its own file and is registered in
# teleloco_main.cpp. offline/ holds what never runs per tick: `teleloco model` and `teleloco hqp`
# and their text helpers (a library of their own so that tests can use them).
find_package(CLI11 CONFIG REQUIRED)
# JSON input of the offline tools; host build only, never in control/.
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(teleloco_cli_text offline/number_list.cpp offline/json_writer.cpp offline/line_output.cpp)
target_include_directories(teleloco_cli_text PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_cli_text PRIVATE teleloco_flags)

# The cyclic executive, the telemetry path and the teleoperation system's tick over the HAL.
add_library(teleloco_executive telemetry/csv_log_writer.cpp teleop/station_system.cpp teleop/robot_system.cpp)
target_include_directories(teleloco_executive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_executive PUBLIC teleloco_hal teleloco_follower teleloco_interfaces
                      teleloco_hqp Threads::Threads PRIVATE teleloco_flags)

# The loop's timing in JSON and text (after the loop only).
add_library(teleloco_timing_report executive/timing_report.cpp)
target_include_directories(teleloco_timing_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_timing_report PUBLIC teleloco_hal nlohmann_json::nlohmann_json PRIVATE teleloco_flags)

# The composition root of `teleloco sim` (a library, so that tests can drive it tick by tick).
add_library(teleloco_sim_run sim/sim_experiment.cpp sim/truth_trace.cpp sim/experiment_rig.cpp sim/sim_run.cpp sim/sim_report.cpp)
target_link_libraries(teleloco_sim_run PUBLIC teleloco_executive teleloco_sim_devices
                      teleloco_sim_operator teleloco_hal_linux teleloco_urdf teleloco_hqp_config
                      teleloco_timing_report nlohmann_json::nlohmann_json PRIVATE teleloco_flags)

# The start-up configuration of the three deployed programs (robot, station, world) from YAML.
add_library(teleloco_program_config programs/program_config.cpp)
target_link_libraries(teleloco_program_config PUBLIC teleloco_executive teleloco_hal_linux teleloco_sim_devices
                      teleloco_hqp_config PRIVATE teleloco_yaml_reader teleloco_urdf teleloco_flags)

# The deployed programs: the robot, the operator's station, the world of a HIL run, and the UDP
# impairment relay between them.
add_library(teleloco_programs programs/program_run.cpp programs/stop_signal.cpp programs/robot_program.cpp
            programs/station_program.cpp programs/world_program.cpp programs/relay_program.cpp)
target_link_libraries(teleloco_programs PUBLIC teleloco_program_config teleloco_sim_run CLI11::CLI11
                      PRIVATE teleloco_sim_network teleloco_urdf teleloco_flags)

add_executable(teleloco teleloco_main.cpp offline/model_command.cpp offline/hqp_command.cpp offline/hqp_json.cpp
               sim/sim_command.cpp latency_command.cpp keygen_command.cpp data_paths.cpp)
target_link_libraries(teleloco PRIVATE teleloco_programs teleloco_cli_text teleloco_urdf teleloco_hqp teleloco_sim_run
                      teleloco_timing_report CLI11::CLI11 nlohmann_json::nlohmann_json teleloco_flags)
# The shipped files when the command line names none: installed, <prefix>/share/teleloco; else
# this source tree's (firmware/data_paths.h).
# The path on data_paths.cpp alone: on every file it made a build in another folder (a fresh
# clone) miss the compiler cache for all of them.
set_source_files_properties(data_paths.cpp PROPERTIES COMPILE_DEFINITIONS TELELOCO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(teleloco PRIVATE TELELOCO_VERSION="${PROJECT_VERSION}")
