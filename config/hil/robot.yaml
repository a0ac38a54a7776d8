# teleloco robot: the hardware-in-the-loop set-up on one machine (docs/configuration.md, docs/hil.md).
# Everything on 127.0.0.1, the drives on vcan0; the world (world.yaml) serves the follower arm on
# TCP 47100. Ports of the HIL set-up, all fixed so that a capture (tcpdump, candump) reads alike
# every run:
#   47100 TCP  world: follower arm          47110 UDP  world: follower arm commands
#   47101 TCP  world: leader arm            47111 UDP  world: leader arm commands
#   47120 UDP  robot: follower arm states   47121 UDP  station: leader arm states
#   47210 UDP  robot: link                  47220 UDP  station: link
# Every key, its unit, range and default: config/templates/robot.yaml.
model:
  urdf: ../../models/panda/panda.urdf
  stack: ../follower_stack.yaml
arm:
  address: 127.0.0.1
  port: 47100
  local_address: 127.0.0.1
  local_udp_port: 47120
base:
  can_interface: vcan0
  nodes: [1, 2, 3, 4]
  controller_node: 127
  mode: profile_velocity
  cycle_ms: 5
link:
  local_address: 127.0.0.1
  local_port: 47210
  peer_address: 127.0.0.1
  peer_port: 47220
  key_file: link.key                # written by toolchain/hil-run.sh (teleloco keygen) if missing
  hold_ms: 20
  lost_ms: 200
realtime:
  policy: best-effort      # a development machine or the emulated guest: take what is granted
  cpu: -1                  # three programs on few CPUs: none pinned
time:
  time_scale: 1.0          # the HIL script may lower it (an emulated guest cannot keep 1 kHz)
log: robot.csv
duration_s: 0              # until SIGINT / SIGTERM
