teleloco_add_test(test_arm_wire SOURCES test_arm_wire.cpp LIBS teleloco_wire)
teleloco_add_test(test_link_wire SOURCES test_link_wire.cpp LIBS teleloco_wire PkgConfig::SODIUM)
# The arm server, the relay and the client each on a thread of their own.
teleloco_add_test(test_udp_arm SOURCES test_udp_arm.cpp LIBS teleloco_arm_rig THREADED)
# Real-time loopback runs of up to 10 s: alone, so that no other test steals their cores; on the
# host only (label host-only): their loss statistics need a machine that keeps 1 kHz, which
# qemu-user does not.
teleloco_add_test(test_udp_arm_link SOURCES test_udp_arm_link.cpp LIBS teleloco_arm_rig
                  PROPERTIES RUN_SERIAL TRUE LABELS host-only)
# The link's transport on loopback; one test runs 0.8 s in real time through the relay: alone.
teleloco_add_test(test_udp_link SOURCES test_udp_link.cpp LIBS teleloco_hal_linux teleloco_sim_network
                  PROPERTIES RUN_SERIAL TRUE LABELS host-only THREADED)
# The link's authentication, sessions and replay window against an attacker on loopback.
teleloco_add_test(test_udp_link_security SOURCES test_udp_link_security.cpp LIBS teleloco_hal_linux)
teleloco_add_test(test_cia402_base SOURCES test_cia402_base.cpp LIBS teleloco_hal_linux teleloco_sim_devices)
teleloco_add_test(test_evdev_events SOURCES test_evdev_events.cpp LIBS teleloco_evdev_events)
# CAN over UDP (docs/protocols.md §2.6): the datagram, the transport on loopback, the transport
# a configuration string names, and the base driver against the drives over it.
teleloco_add_test(test_udp_can_wire SOURCES test_udp_can_wire.cpp LIBS teleloco_wire)
teleloco_add_test(test_udp_can SOURCES test_udp_can.cpp LIBS teleloco_hal_linux)
teleloco_add_test(test_can_transports SOURCES test_can_transports.cpp LIBS teleloco_hal_linux)
teleloco_add_test(test_cia402_base_udp SOURCES test_cia402_base_udp.cpp
                  LIBS teleloco_hal_linux teleloco_sim_devices)
# The triple buffer between a reader thread and the loop.
teleloco_add_test(test_latest_value SOURCES test_latest_value.cpp THREADED)
# The real-time set-up; enterRealtime runs in forked children.
teleloco_add_test(test_realtime_setup SOURCES test_realtime_setup.cpp LIBS teleloco_hal_linux)
