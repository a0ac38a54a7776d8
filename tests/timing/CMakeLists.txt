# Instructions per tick under callgrind, held against the bounds in tick_instructions.bounds
# (issue #11 §3). The counts belong to the default preset's build: neither the sanitizer build
# nor a cross build runs it.
find_program(VALGRIND valgrind)
if(VALGRIND AND NOT TELELOCO_INSTRUMENTED AND NOT CMAKE_CROSSCOMPILING)
  add_executable(tick_instructions tick_instructions.cpp)
  target_link_libraries(tick_instructions PRIVATE teleloco_sim_run teleloco_hqp_scenarios teleloco_source_dir
                        teleloco_flags)
  target_include_directories(tick_instructions PRIVATE ${PROJECT_SOURCE_DIR})
  # The copy callgrind runs: without debug information its output is a tenth (tick_instructions.cpp).
  add_custom_command(TARGET tick_instructions POST_BUILD
                     COMMAND ${CMAKE_OBJCOPY} --strip-debug $<TARGET_FILE:tick_instructions>
                             $<TARGET_FILE:tick_instructions>.nodebug)
  add_test(NAME TickInstructions.WithinTheirBounds
           COMMAND tick_instructions --bounds ${CMAKE_CURRENT_SOURCE_DIR}/tick_instructions.bounds
                   --valgrind ${VALGRIND})
  # callgrind runs the simulation ~50× slower: alone, so that it does not slow the rest.
  set_tests_properties(TickInstructions.WithinTheirBounds PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)
endif()
