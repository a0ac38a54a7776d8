# control/: pure computation. teleloco_model depends on Eigen only; the URDF loader, which runs
# once at start-up, is its own library so that nothing per-tick links urdfdom.
add_library(teleloco_model
  model/model_builder.cpp
  model/kinematics.cpp
  model/dynamics.cpp
  model/operational_space.cpp
  model/indices.cpp
  model/update.cpp)
target_include_directories(teleloco_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_model PUBLIC Eigen3::Eigen PRIVATE teleloco_flags)
# The per-tick numerics never read errno after a math function; with it kept, each std::sqrt is
# the instruction plus a test and a call kept for errno (13 per model update, ~10 per HQP
# level). The results are the same to the bit: only whether errno is written changes.
set(TELELOCO_PER_TICK_MATH_FLAGS -fno-math-errno)
target_compile_options(teleloco_model PRIVATE ${TELELOCO_PER_TICK_MATH_FLAGS})

add_library(teleloco_urdf model/urdf_loader.cpp)
target_link_libraries(teleloco_urdf PUBLIC teleloco_model PRIVATE urdfdom::urdfdom_model teleloco_flags)

# The hierarchical QP, its tasks and constraints (paper Sec. II-B to II-E).
add_library(teleloco_hqp hqp/kinematic_box.cpp hqp/tasks.cpp hqp/solver.cpp hqp/general_rows.cpp hqp/stack.cpp)
target_link_libraries(teleloco_hqp PUBLIC teleloco_model PRIVATE teleloco_flags)
target_compile_options(teleloco_hqp PRIVATE ${TELELOCO_PER_TICK_MATH_FLAGS})

# Start-up loading of configuration from YAML. Debian's yaml-cpp development package
# cannot be installed for two architectures at once, so the cross build goes without it.
if(CMAKE_CROSSCOMPILING)
  find_package(yaml-cpp QUIET)
else()
  find_package(yaml-cpp REQUIRED)
endif()
if(yaml-cpp_FOUND)
  # The shared reader of every YAML file (key paths, ranges, units, unknown keys are errors).
  add_library(teleloco_yaml_reader config/yaml_reader.cpp)
  target_link_libraries(teleloco_yaml_reader PUBLIC teleloco_model yaml-cpp PRIVATE teleloco_flags)
  add_library(teleloco_hqp_config hqp/stack_config.cpp)
  target_link_libraries(teleloco_hqp_config PUBLIC teleloco_hqp PRIVATE teleloco_yaml_reader teleloco_flags)
endif()

# The operator interfaces (paper Sec. II-A).
add_library(teleloco_interfaces interfaces/motion_axis_processor.cpp interfaces/mouse_mapping.cpp
  interfaces/leader_arm.cpp interfaces/mouse_teleoperation.cpp interfaces/arm_teleoperation.cpp
  interfaces/operator_reference.cpp)
target_link_libraries(teleloco_interfaces PUBLIC teleloco_model teleloco_hqp PRIVATE teleloco_flags)

# The follower's base and arm controllers.
add_library(teleloco_follower base/mecanum.cpp follower/torque_safety.cpp follower/joint_impedance.cpp
  follower/follower_arm.cpp)
target_link_libraries(teleloco_follower PUBLIC teleloco_model teleloco_hqp PRIVATE teleloco_flags)

# The experiments' measures (paper Tables I and II).
add_library(teleloco_metrics metrics/metrics.cpp)
target_link_libraries(teleloco_metrics PUBLIC teleloco_model PRIVATE teleloco_flags)
