# The synthetic operator, the experiments' scenes and their referees: pure computation over the
# world's ground truth (no ODE), so that it builds and is tested on its own.
add_library(teleloco_sim_operator STATIC
  ${PROJECT_SOURCE_DIR}/sim_hal/world/scene.cpp
  min_jerk.cpp
  human_noise.cpp
  perception.cpp
  actuation.cpp
  operator_core.cpp
  path_tracking_operator.cpp
  target_selection_operator.cpp
  path_tracking_referee.cpp
  target_selection_referee.cpp)
target_include_directories(teleloco_sim_operator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(teleloco_sim_operator
  PUBLIC teleloco_model teleloco_metrics teleloco_interfaces teleloco_follower
  PRIVATE teleloco_flags)
