# Test support: the allocation counter and seeded random states.
# An object library, so that every test links the counter (and the --wrap targets it defines)
# even when it never uses the guard itself.
add_library(teleloco_test_support OBJECT support/alloc_guard.cpp)
target_include_directories(teleloco_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_test_support PUBLIC teleloco_model GTest::gtest GTest::gtest_main
                      PRIVATE teleloco_flags)
# Route malloc and friends called from the test's own objects (and the static project libraries)
# through the counter; operator new is replaced in alloc_guard.cpp.
target_link_options(teleloco_test_support INTERFACE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign")
target_compile_definitions(teleloco_test_support PUBLIC
  TELELOCO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The recorded closed-loop HQP ticks shared by bench_hqp and test_hqp_replay.
add_library(teleloco_hqp_scenarios STATIC support/hqp_scenarios.cpp)
target_include_directories(teleloco_hqp_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_hqp_scenarios PUBLIC teleloco_hqp teleloco_urdf PRIVATE teleloco_flags)
target_compile_definitions(teleloco_hqp_scenarios PRIVATE TELELOCO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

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

# teleloco_add_test(NAME SOURCES... [LIBS ...]): one gtest executable, discovered into ctest.
function(teleloco_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE teleloco_test_support teleloco_flags ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(control)
if(NOT TELELOCO_CONTROL_ONLY)
  add_subdirectory(sim_hal)
  add_subdirectory(firmware)
endif()
if(TELELOCO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
