# The source tree's path, in one translation unit (tests/support/source_dir.h says why).
add_library(teleloco_source_dir STATIC support/source_dir.cpp)
target_include_directories(teleloco_source_dir PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(teleloco_source_dir PRIVATE TELELOCO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(teleloco_source_dir PRIVATE teleloco_flags)

# Test support: the allocation counter and seeded random states.
# An object library, so that every test links the counter (and the --wrap targets it defines)
# even when it never uses the guard itself.
add_library(teleloco_test_support OBJECT support/alloc_guard.cpp)
target_include_directories(teleloco_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_test_support PUBLIC teleloco_model teleloco_source_dir GTest::gtest
                      GTest::gtest_main PRIVATE teleloco_flags)
# Route malloc and friends called from the test's own objects (and the static project libraries)
# through the counter; operator new is replaced in alloc_guard.cpp.
target_link_options(teleloco_test_support INTERFACE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign")

# The recorded closed-loop HQP ticks shared by bench_hqp and test_hqp_replay.
add_library(teleloco_hqp_scenarios STATIC support/hqp_scenarios.cpp)
target_include_directories(teleloco_hqp_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_hqp_scenarios PUBLIC teleloco_hqp teleloco_urdf teleloco_source_dir
                      PRIVATE teleloco_flags)

# The arm protocol's bench: the world's arm behind the arm server, the relay, a holding client
# (shared by the driver's tests and its benchmark).
if(NOT TELELOCO_CONTROL_ONLY)
  find_package(Threads REQUIRED)
  add_library(teleloco_arm_rig STATIC support/arm_rig.cpp)
  target_include_directories(teleloco_arm_rig PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(teleloco_arm_rig PUBLIC teleloco_hal_linux teleloco_sim_devices teleloco_sim_network
                        teleloco_urdf teleloco_source_dir Threads::Threads PRIVATE teleloco_flags)
endif()

# KDL (Debian's orocos-kdl and kdl-parser) as the independent reference; host builds only.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(orocos_kdl REQUIRED)
  # kdl_parser's CMake package drags in ament (ROS 2) machinery; the library and header suffice.
  find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
  find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
  add_library(teleloco_kdl_reference STATIC support/kdl_reference.cpp)
  target_include_directories(teleloco_kdl_reference PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(teleloco_kdl_reference SYSTEM PUBLIC
    ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(teleloco_kdl_reference PUBLIC teleloco_model
    ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} PRIVATE teleloco_flags)
endif()

# teleloco_add_test(NAME SOURCES... [LIBS ...] [DEFINITIONS ...] [DEPENDS ...] [PROPERTIES ...]
#                   [THREADED]): one gtest executable, discovered into ctest; PROPERTIES go to every
# test it holds (e.g. RUN_SERIAL TRUE), DEPENDS are targets built before it. THREADED: it runs
# threads of the project's (telemetry writer, evdev reader, link, relay, arm server), so it is in
# the ThreadSanitizer build (preset tsan), which holds only these and builds them as the target
# threaded_tests.
if(TELELOCO_SANITIZE_THREAD)
  add_custom_target(threaded_tests)
endif()
function(teleloco_add_test name)
  cmake_parse_arguments(ARG "THREADED" "" "SOURCES;LIBS;DEFINITIONS;DEPENDS;PROPERTIES" ${ARGN})
  if((TELELOCO_SANITIZE_THREAD AND NOT ARG_THREADED) OR TELELOCO_FUZZ)
    return()  # the fuzz build holds the harnesses only (tests/fuzz)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE teleloco_test_support teleloco_flags ${ARG_LIBS})
  if(ARG_DEFINITIONS)
    target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  endif()
  if(ARG_DEPENDS)
    add_dependencies(${name} ${ARG_DEPENDS})
  endif()
  if(TELELOCO_SANITIZE_THREAD)
    add_dependencies(threaded_tests ${name})
  endif()
  if(ARG_PROPERTIES)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(control)
if(NOT TELELOCO_CONTROL_ONLY)
  add_subdirectory(hal)
  add_subdirectory(hil)
  add_subdirectory(sim_hal)
  add_subdirectory(firmware)
  add_subdirectory(timing)
  add_subdirectory(install)
  add_subdirectory(cross)
  add_subdirectory(fuzz)
endif()
if(TELELOCO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
