# firmware/: the teleloco program. Each subcommand lives in its own file and is registered in
# teleloco_main.cpp; the text helpers are a library of their own so that tests can use them.
find_package(CLI11 CONFIG REQUIRED)
# JSON input of the offline tools; host build only, never in control/.
find_package(nlohmann_json 3 REQUIRED)

add_library(teleloco_cli_text number_list.cpp json_writer.cpp line_output.cpp)
target_include_directories(teleloco_cli_text PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_cli_text PRIVATE teleloco_flags)

add_executable(teleloco teleloco_main.cpp model_command.cpp hqp_command.cpp hqp_json.cpp)
target_link_libraries(teleloco PRIVATE teleloco_cli_text teleloco_urdf teleloco_hqp CLI11::CLI11
                      nlohmann_json::nlohmann_json teleloco_flags)
# The model the program uses when --urdf is not given: the one in this source tree.
target_compile_definitions(teleloco PRIVATE
  TELELOCO_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/models/panda/panda.urdf")
