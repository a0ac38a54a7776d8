# The device side of the wire protocols: the CiA 402 drive emulator against a hand-written master.
teleloco_add_test(test_cia402_drives SOURCES test_cia402_drives.cpp LIBS teleloco_sim_devices)
