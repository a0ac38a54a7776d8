levels:
  - tasks:
      - task: clik_pose
