# Hardware-in-the-loop tests: real kernel facilities (SocketCAN on vcan0, uinput, netem, veth)
# that the project's machines lack. Labelled 'hil': the host presets exclude them and
# toolchain/hil/run_hil_tests.sh runs them in the qemu guest; with vcan0 up, run them directly
# with 'ctest --test-dir build/default -L hil' (docs/hil.md).
teleloco_add_test(test_socketcan_hil SOURCES test_socketcan_hil.cpp LIBS teleloco_hal_linux
                  PROPERTIES LABELS hil)
teleloco_add_test(test_cia402_base_hil SOURCES test_cia402_base_hil.cpp
                  LIBS teleloco_hal_linux teleloco_sim_devices PROPERTIES LABELS hil)
teleloco_add_test(test_udp_arm_hil SOURCES test_udp_arm_hil.cpp LIBS teleloco_arm_rig
                  PROPERTIES LABELS hil)
teleloco_add_test(test_uinput_devices_hil SOURCES test_uinput_devices_hil.cpp
                  LIBS teleloco_sim_devices PkgConfig::LIBEVDEV PROPERTIES LABELS hil)
teleloco_add_test(test_evdev_input_hil SOURCES test_evdev_input_hil.cpp
                  LIBS teleloco_hal_linux teleloco_sim_devices PROPERTIES LABELS hil)
