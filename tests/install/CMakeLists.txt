# The Debian package of this build, unpacked into a fresh prefix and run from there; the cross
# build's (arm64) under its emulator.
find_program(DPKG_DEB dpkg-deb)
if(DPKG_DEB AND NOT TELELOCO_INSTRUMENTED)
  add_test(NAME Install.ThePackageRunsFromAFreshPrefix
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_runs.sh ${PROJECT_BINARY_DIR} ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(Install.ThePackageRunsFromAFreshPrefix PROPERTIES TIMEOUT 600)
endif()
