# `cmake --install` and the Debian packages (CPack): the program, the shipped model and
# configuration, the systemd units and the deployment guide. Layout under the prefix:
#   bin/teleloco
#   share/teleloco/models/…, share/teleloco/config/{follower_stack.yaml, hil/, templates/}
#   lib/systemd/system/teleloco-{robot,station}.service
#   share/doc/teleloco/{deployment.md, README.md}
# The relative paths inside the shipped configs (../../models/…) hold in share/teleloco as in the
# source tree; `teleloco sim` finds share/teleloco beside bin/ (firmware/data_paths.h).
include(GNUInstallDirs)

install(TARGETS teleloco RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/teleloco/models)
install(FILES ${PROJECT_SOURCE_DIR}/config/follower_stack.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/teleloco/config)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/hil ${PROJECT_SOURCE_DIR}/config/templates
        DESTINATION ${CMAKE_INSTALL_DATADIR}/teleloco/config)
# The package puts them in /usr/lib/systemd/system (where systemd looks; /lib is /usr/lib).
install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/teleloco-robot.service
              ${PROJECT_SOURCE_DIR}/config/systemd/teleloco-station.service
        DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/docs/deployment.md ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME teleloco)
set(CPACK_PACKAGE_VENDOR "teleloco")
set(CPACK_PACKAGE_CONTACT "teleloco developers <teleloco@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the build keeps its debug information; the package does not
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # teleloco_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "file:///usr/share/doc/teleloco/README.md")
# The shared libraries' packages, as dpkg-shlibdeps finds them from the binary (amd64); a cross
# build names the arm64 ones itself (dpkg-shlibdeps needs the target's package database). Not
# libode8 there: the arm64 program carries its own ODE (toolchain/arm64-sysroot.sh says why).
if(CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1, liburdfdom-model3.0, libconsole-bridge1.0, libtinyxml2.6.2v5, libevdev2, libyaml-cpp0.7, libsodium23")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
endif()
# What `teleloco latency` runs beside itself; recommended, not needed to control a robot.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "rt-tests")
include(CPack)
