# The ODE world against our model, the drive model, determinism, validation, allocations.
teleloco_add_test(test_sim_world
  SOURCES test_world_arm.cpp test_world_drive.cpp test_world_misc.cpp
  LIBS teleloco_sim_world teleloco_urdf)
