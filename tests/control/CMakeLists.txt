teleloco_add_test(test_model
  SOURCES model/test_urdf_loader.cpp model/test_model_identities.cpp model/test_model_alloc.cpp
          model/test_sin_cos.cpp
  LIBS teleloco_urdf)

teleloco_add_test(test_hqp
  SOURCES hqp/test_kinematic_box.cpp hqp/test_tasks.cpp hqp/test_solver.cpp hqp/hqp_reference.cpp
          hqp/test_stack.cpp
  LIBS teleloco_hqp teleloco_urdf)
teleloco_add_test(test_hqp_replay
  SOURCES hqp/test_hqp_replay.cpp hqp/hqp_reference.cpp
  LIBS teleloco_hqp_scenarios)
if(TARGET teleloco_hqp_config)
  teleloco_add_test(test_hqp_config
    SOURCES hqp/test_stack_config.cpp
    LIBS teleloco_hqp_config teleloco_urdf)
endif()

# KDL (test-only, host only) is the independent reference for kinematics and dynamics.
if(NOT CMAKE_CROSSCOMPILING)
  teleloco_add_test(test_model_vs_kdl
    SOURCES model/test_model_vs_kdl.cpp
    LIBS teleloco_urdf teleloco_kdl_reference)
endif()

teleloco_add_test(test_interfaces
  SOURCES interfaces/test_mouse_interface.cpp interfaces/test_leader_arm.cpp
          interfaces/test_mode_switching.cpp interfaces/test_operator_reference.cpp
  LIBS teleloco_interfaces teleloco_follower teleloco_urdf)

teleloco_add_test(test_follower
  SOURCES follower/test_follower.cpp follower/test_follower_arm.cpp follower/test_torque_safety.cpp
  LIBS teleloco_follower teleloco_urdf)

teleloco_add_test(test_metrics
  SOURCES metrics/test_metrics.cpp
  LIBS teleloco_metrics)
