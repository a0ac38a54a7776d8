# The device side of the wire protocols: the CiA 402 drive emulator against a hand-written master.
teleloco_add_test(test_cia402_drives SOURCES test_cia402_drives.cpp LIBS teleloco_sim_devices)
# The simulated arm's own holding and the in-process arm's release.
teleloco_add_test(test_sim_arm SOURCES test_sim_arm.cpp LIBS teleloco_sim_devices teleloco_urdf)
