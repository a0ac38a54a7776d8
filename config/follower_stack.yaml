# The follower arm's HQP stack (paper Sec. II-E), read at start-up by TaskStack.
# Level 1: CLIK (eq. 7). Level 2: joint range availability (eq. 8) and manipulability (eq. 15),
# weighted together. Level 3: regularisation (eqs. 9-10). The kinematic box of eq. 17 (position,
# velocity from the URDF; acceleration below) holds at every level.
dt: 0.001                                   # control period [s]
qdd_max: [15, 7.5, 10, 12.5, 15, 20, 20]    # joint acceleration limits [rad/s^2]
solver:
  max_iterations: 64                        # active-set iterations per solve, all levels
  rank_tolerance: 1.0e-9                    # pivot below which a direction is dropped (see README)
levels:
  - damping: 0.0
    tasks:
      - {task: clik_pose, gain: 20.0, weight: 1.0}       # K_p [1/s]
  - tasks:
      - {task: joint_range, gain: 0.2, weight: 1.0}      # return rate to mid-range [1/s]
      # Eq. 15's row, its demand capped at a gradient-ascent step q̇ = ascent_gain ∇m [rad²/s]:
      # as printed (no ascent_gain, weight 1e7) it drove joint 2 in a relay at its acceleration
      # bound all through the draw (README, "The manipulability task"). Its row has ~1e-4
      # coefficients (Δt ∇m), hence the weight.
      - {task: manipulability, weight: 1.0e9, ascent_gain: 50.0}
  - tasks:
      - {task: regularisation, weight: 1.0}
