# Coverage-guided fuzzing of every parser and decoder (issue #12): one harness per entry point,
# `harness_<name>.cpp` defining LLVMFuzzerTestOneInput, with its seed corpus in corpus/<name>/
# (valid inputs, and every input that once crashed it, kept as a regression case).
#
# teleloco_add_fuzzer(NAME SOURCES ... [LIBS ...] [DICT FILE])
#   fuzz build (preset fuzz, clang): the libFuzzer program fuzz_<name> (target `fuzzers`) and the
#     ctest Fuzz.<name> (label fuzz), which fuzzes it for TELELOCO_FUZZ_SECONDS on a copy of its
#     corpus (run_fuzzer.sh: what it finds stays in the build folder, never in the sources);
#   every other build but ThreadSanitizer's: the same harness behind corpus_runner.cpp, the ctest
#     FuzzCorpus.<name>, which replays each file of the corpus once.
set(TELELOCO_FUZZ_SECONDS 30 CACHE STRING "How long each Fuzz.* test fuzzes [s]")
if(TELELOCO_FUZZ)
  add_custom_target(fuzzers)
endif()

# A leak inside urdfdom that no caller can free (lsan.supp says which and why).
set(lsan "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")

function(teleloco_add_fuzzer name)
  cmake_parse_arguments(ARG "" "DICT" "SOURCES;LIBS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(TELELOCO_FUZZ)
    add_executable(fuzz_${name} ${ARG_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE teleloco_flags teleloco_source_dir ${ARG_LIBS})
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${name})
    set(dictionary "")
    if(ARG_DICT)
      set(dictionary ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
    endif()
    add_test(NAME Fuzz.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}> ${corpus}
                     ${CMAKE_CURRENT_BINARY_DIR}/findings/${name} ${TELELOCO_FUZZ_SECONDS} ${dictionary})
    math(EXPR timeout "${TELELOCO_FUZZ_SECONDS} * 3 + 60")
    set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout} ENVIRONMENT "${lsan}")
  elseif(NOT TELELOCO_SANITIZE_THREAD)
    add_executable(fuzz_corpus_${name} ${ARG_SOURCES} corpus_runner.cpp)
    target_link_libraries(fuzz_corpus_${name} PRIVATE teleloco_flags teleloco_source_dir ${ARG_LIBS})
    target_include_directories(fuzz_corpus_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    add_test(NAME FuzzCorpus.${name} COMMAND fuzz_corpus_${name} ${corpus})
    set_tests_properties(FuzzCorpus.${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${lsan}")
  endif()
endfunction()

# The harnesses (one per entry point; see each file's head for what it checks).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# The harnesses find the shipped files (models/, config/) in this source tree: through
# teleloco_source_dir (teleloco_add_fuzzer links it), and the one firmware file compiled here.
set_source_files_properties(${PROJECT_SOURCE_DIR}/firmware/data_paths.cpp PROPERTIES
                            COMPILE_DEFINITIONS TELELOCO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# What a harness that ticks the robot or the station links (fuzz_support.h's rigs).
set(rig_libs teleloco_executive teleloco_hal_linux teleloco_urdf)

# Start-up loaders: they refuse bad input with an exception naming the file.
teleloco_add_fuzzer(urdf SOURCES harness_urdf.cpp LIBS teleloco_urdf teleloco_wire DICT urdf.dict)
teleloco_add_fuzzer(stack_config SOURCES harness_stack_config.cpp LIBS teleloco_hqp_config ${rig_libs}
                    DICT stack_config.dict)
teleloco_add_fuzzer(robot_config SOURCES harness_robot_config.cpp LIBS teleloco_program_config ${rig_libs}
                    DICT program_config.dict)
teleloco_add_fuzzer(station_config SOURCES harness_station_config.cpp LIBS teleloco_program_config ${rig_libs}
                    DICT program_config.dict)
teleloco_add_fuzzer(world_config SOURCES harness_world_config.cpp LIBS teleloco_program_config ${rig_libs}
                    DICT program_config.dict)
# The offline tools' line readers (their sources are the teleloco executable's).
teleloco_add_fuzzer(hqp_json SOURCES harness_hqp_json.cpp ${PROJECT_SOURCE_DIR}/firmware/offline/hqp_json.cpp
                    LIBS teleloco_hqp teleloco_wire nlohmann_json::nlohmann_json DICT hqp_json.dict)
teleloco_add_fuzzer(model_batch SOURCES harness_model_batch.cpp ${PROJECT_SOURCE_DIR}/firmware/offline/model_command.cpp
                    ${PROJECT_SOURCE_DIR}/firmware/data_paths.cpp
                    LIBS teleloco_cli_text teleloco_urdf teleloco_wire CLI11::CLI11 nlohmann_json::nlohmann_json)
# Per-tick decoders: a valid message or a counted drop; where the output feeds a controller, a tick.
teleloco_add_fuzzer(arm_state SOURCES harness_arm_state.cpp LIBS ${rig_libs})
teleloco_add_fuzzer(arm_command SOURCES harness_arm_command.cpp LIBS teleloco_wire)
# The arm emulator's TCP stream handling, over a real connection (not only its decoders).
teleloco_add_fuzzer(arm_tcp SOURCES harness_arm_tcp.cpp LIBS teleloco_arm_rig)
teleloco_add_fuzzer(link_command SOURCES harness_link_command.cpp LIBS ${rig_libs})
teleloco_add_fuzzer(link_status SOURCES harness_link_status.cpp LIBS ${rig_libs})
teleloco_add_fuzzer(udp_can SOURCES harness_udp_can.cpp LIBS teleloco_hal_linux)
teleloco_add_fuzzer(cia402_master SOURCES harness_cia402_master.cpp LIBS teleloco_hal_linux teleloco_sim_devices)
teleloco_add_fuzzer(cia402_drives SOURCES harness_cia402_drives.cpp LIBS teleloco_hal_linux teleloco_sim_devices)
teleloco_add_fuzzer(evdev SOURCES harness_evdev.cpp LIBS teleloco_evdev_events ${rig_libs})

# The binary seeds (corpus/*/seed_*.bin) are the encoders' output: fuzz_make_seeds writes them,
# and a test fails when the committed ones are no longer what the encoders make.
if(NOT TELELOCO_FUZZ AND NOT TELELOCO_SANITIZE_THREAD)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE teleloco_flags teleloco_wire)
  add_test(NAME FuzzSeeds.AreTheEncodersOutput
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/seeds_current.sh ${CMAKE_CURRENT_SOURCE_DIR}/corpus
                   ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:fuzz_make_seeds>)
endif()
