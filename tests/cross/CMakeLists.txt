# The aarch64 build against the host's: the same seed, the same metrics (same_metrics.sh). Needs
# the default preset's teleloco, built before this one (toolchain/test.sh builds it first).
if(CMAKE_CROSSCOMPILING)
  add_test(NAME CrossBuild.TheSameSeedGivesTheHostsMetrics
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/same_metrics.sh ${PROJECT_SOURCE_DIR}/build/default/firmware/teleloco
                   $<TARGET_FILE:teleloco> ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(CrossBuild.TheSameSeedGivesTheHostsMetrics PROPERTIES TIMEOUT 900)
endif()
