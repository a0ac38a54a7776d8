cmake_minimum_required(VERSION 3.25)
project(teleloco VERSION 0.1.0 DESCRIPTION "Reconfigurable tele-locomanipulation controller" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TELELOCO_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(TELELOCO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TELELOCO_CONTROL_ONLY "Build only control/ and its unit tests (the cross build)" OFF)
option(TELELOCO_BUILD_TESTS "Build the tests" ON)
option(TELELOCO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

include(toolchain/cmake/compiler_flags.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)

if(TELELOCO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(control)
if(NOT TELELOCO_CONTROL_ONLY)
  add_subdirectory(hal)
  add_subdirectory(sim_hal)
  add_subdirectory(firmware)
endif()
if(TELELOCO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
