dt: 0.002
qdd_max: [10, 10, 10, 10, 10, 10, 10]
solver: {max_iterations: 32, rank_tolerance: 1.0e-8}
levels:
  - damping: 0.01
    tasks:
      - {task: clik_position, gain: 10.0}
      - {task: clik_orientation, gain: 5.0, weight: 0.5}
  - tasks:
      - {task: posture, gain: 2.0, posture: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]}
      - {task: dynamic_manipulability, weight: 1.0e6}
  - tasks:
      - {task: regularisation}
