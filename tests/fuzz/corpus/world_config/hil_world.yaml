# teleloco world: the simulated robot, leader and operator devices of the hardware-in-the-loop
# set-up on one machine (docs/configuration.md). Ports: see robot.yaml. Every key:
# config/templates/world.yaml.
model:
  urdf: ../../models/panda/panda.urdf
follower_arm:
  address: 127.0.0.1
  port: 47100
  udp_port: 47110
leader_arm:
  address: 127.0.0.1
  port: 47101
  udp_port: 47111
drives:
  can_interface: vcan0
  nodes: [1, 2, 3, 4]      # as the robot's base.nodes
  gear_ratio: 20.0         # as the robot's base.gear_ratio
  encoder_counts_per_rev: 4096
mouse:
  vendor: 0x256f
  product: 0xc635
  axes: relative
keys:
  codes: {locomotion: 38, manipulation: 50, motion_mode: 57, engage: 18}
time:
  time_scale: 1.0
experiment:                # the paper's full experiments; CI's short variants lower these
  path_turns: 5
  target_seconds: 60
  approach_scale: 1.0
connect_timeout_s: 30
