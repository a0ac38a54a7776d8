# The ODE physics world: the follower (mecanum base + arm) and the leader arm.
add_library(teleloco_sim_world STATIC world.cpp ode_arm.cpp wheel_drive.cpp mecanum_floor.cpp settings_check.cpp)
target_link_libraries(teleloco_sim_world
  PUBLIC teleloco_model teleloco_follower PkgConfig::ODE
  PRIVATE teleloco_flags)
