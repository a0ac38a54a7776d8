# The teleloco program's text helpers, and the program itself run as a child process.
# nlohmann_json reads the string fields of the program's output (the tiny json_reader has none).
find_package(nlohmann_json 3 REQUIRED)
teleloco_add_test(test_firmware
  SOURCES test_number_list.cpp test_json_writer.cpp test_model_command.cpp test_hqp_command.cpp
          run_program.cpp json_reader.cpp
  LIBS teleloco_cli_text nlohmann_json::nlohmann_json)
target_compile_definitions(test_firmware PRIVATE TELELOCO_EXECUTABLE="$<TARGET_FILE:teleloco>")
# The tests run the executable, so it must be built first.
add_dependencies(test_firmware teleloco)
