# The Debian package of this build, unpacked into a fresh prefix and run from there.
find_program(DPKG_DEB dpkg-deb)
if(DPKG_DEB AND NOT TELELOCO_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME Install.ThePackageRunsFromAFreshPrefix
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_runs.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(Install.ThePackageRunsFromAFreshPrefix PROPERTIES TIMEOUT 600)
endif()
