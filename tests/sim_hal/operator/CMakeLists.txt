# The synthetic operator, the scenes and the referees; closed loop against a kinematic stand-in.
teleloco_add_test(test_sim_operator
  SOURCES test_min_jerk.cpp test_perception.cpp test_conveyor.cpp test_referees.cpp
          test_operator.cpp test_closed_loop.cpp
  LIBS teleloco_sim_operator)
