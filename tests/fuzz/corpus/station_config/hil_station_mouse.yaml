# teleloco station: the hardware-in-the-loop set-up on one machine (docs/configuration.md).
# The leader arm is the world's (TCP 47101); the 3D mouse and the mode keys are the world's uinput
# devices. Ports: see robot.yaml. Every key: config/templates/station.yaml.
model:
  urdf: ../../models/panda/panda.urdf
interface: mouse
leader:
  address: 127.0.0.1
  port: 47101
  local_address: 127.0.0.1
  local_udp_port: 47121
mouse:                     # the world's virtual SpaceMouse Compact, found by its USB ids
  vendor: 0x256f
  product: 0xc635
keys: none
link:
  local_address: 127.0.0.1
  local_port: 47220
  peer_address: 127.0.0.1
  peer_port: 47210
  key_file: link.key                # written by toolchain/hil-run.sh (teleloco keygen) if missing
  hold_ms: 20
  lost_ms: 200
control:
  leader_impedance:
    # The leader stand's ergonomic posture (the world's leader_q0); the pivot is the tip there.
    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]
realtime:
  policy: best-effort      # a development machine or the emulated guest: take what is granted
  cpu: -1                  # three programs on few CPUs: none pinned
time:
  time_scale: 1.0
log: station.csv
status_line: false         # the HIL script reads the log, not a terminal
duration_s: 0
