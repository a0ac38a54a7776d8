# teleloco world — template for the simulated world (robot, leader, operator devices) that stands
# in for the hardware. Set the REQUIRED keys, delete what you keep at its default. Every key is
# listed as `key: default  # [unit] range — why`; an unknown key, a value out of range or a missing
# required key stops the program before anything starts (docs/configuration.md). Relative paths
# resolve against this file's folder; times are in ms (keys ending _ms) unless the key says _s.

model:
  urdf: ../../models/panda/panda.urdf   # REQUIRED — both arms' URDF

follower_arm:                           # the follower's arm protocol server (docs/protocols.md §1)
  address: 127.0.0.1                    # [IPv4] — bind address of both sockets
  port: 47100                           # REQUIRED [TCP port] 1–65535 — the robot's arm.port
  udp_port: 0                           # [UDP port] 0–65535, 0: ephemeral (announced to the robot) — commands
  lost_command_limit: 20                # [cycles] 2–1000 — missing commands in a row that trigger the reflex
  tau_max: [87, 87, 87, 87, 12, 12, 12] # [N·m] each (0, 1000] — commands are clipped to it

leader_arm:                             # the leader's (interface arm); its ports differ from the follower's
  address: 127.0.0.1                    # [IPv4]
  port: 47101                           # REQUIRED [TCP port] 1–65535 — the station's leader.port
  udp_port: 0                           # [UDP port] 0–65535, 0: ephemeral
  lost_command_limit: 20                # [cycles] 2–1000
  tau_max: [87, 87, 87, 87, 12, 12, 12] # [N·m] each (0, 1000]

drives:                                 # the emulated CiA 402 drives; must match the robot's base
  can_interface: vcan0                  # REQUIRED [name] ≤ 15 characters
  nodes: [1, 2, 3, 4]                   # [node id] each 1–127, distinct — the robot's base.nodes
  gear_ratio: 20.0                      # [motor rev per wheel rev] 0.01–1000 — the robot's base.gear_ratio
  encoder_counts_per_rev: 4096          # [counts] 1–1e7 — the robot's base.encoder_counts_per_rev
  boot_delay_ms: 10                     # [ms] 0–10000 — reset → boot-up frame
  mode_switch_delay_ms: 5               # [ms] 0–1000 — 0x6060 write → 0x6061 shows it
  velocity_window: 0.01                 # [rad/s] (0, 10] — |actual − target| for "target reached"

mouse:                                  # the virtual 3D mouse (uinput), interface mouse
  name: 3Dconnexion SpaceMouse Compact  # [text] ≤ 79 characters
  vendor: 0x256f                        # [USB id] 0–0xffff — the station's mouse.vendor
  product: 0xc635                       # [USB id] 0–0xffff — the station's mouse.product
  axes: relative                        # relative | absolute — REL_* (most units) or ABS_* axes
  abs_range: 350                        # [counts] 1–32767 — the ABS axes' ±range

keys:                                   # the virtual keyboard (uinput), both interfaces
  name: teleloco test keyboard          # [text] ≤ 79 characters
  codes:                                # [KEY_* code] each 1–0x2ff, distinct — the station's keys.codes
    locomotion: 38
    manipulation: 50
    motion_mode: 57
    engage: 18

uinput: true                            # true | false — the virtual mouse and keyboard; false on a kernel without
                                        # uinput: the arm interface only, with a station that has keys: none

time:
  time_scale: 1.0                       # [× real time] (0, 1] — the same in the three files

experiment:                             # short variants for CI; the defaults are the paper's experiments
  path_turns: 5                         # [turns] (0, 5] — of the path-tracking drawing
  target_seconds: 60                    # [s] (0, 60] — of the target-selection minute
  approach_scale: 1.0                   # [1] (0, 1] — the base's start distance from the task

connect_timeout_s: 30                   # [s] (0, 3600] — the wait for both controllers to take the arms, on the world's clock (time_scale applies)
