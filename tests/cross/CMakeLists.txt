# The aarch64 build against the host's: the controller's numbers on fixed inputs and the
# simulation's metrics for the same seed, to 1e-9 (same_numbers.sh says what makes it so). Needs the
# default preset's teleloco, built before this one (toolchain/test.sh builds it first).
if(CMAKE_CROSSCOMPILING)
  add_test(NAME CrossBuild.TheControllerComputesTheHostsNumbers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/same_numbers.sh ${PROJECT_SOURCE_DIR}/build/default/firmware/teleloco
                   $<TARGET_FILE:teleloco> ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(CrossBuild.TheControllerComputesTheHostsNumbers PROPERTIES TIMEOUT 900)
endif()
