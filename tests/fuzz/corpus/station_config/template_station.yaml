# teleloco station — template for the operator's station. Copy it, set the REQUIRED keys, delete
# what you keep at its default. Every key is listed as `key: default  # [unit] range — why`; an
# unknown key, a value out of range or a missing required key stops the program before anything
# starts (docs/configuration.md). Relative paths resolve against this file's folder; times are in
# ms (keys ending _ms) unless the key says _s.

model:
  urdf: ../../models/panda/panda.urdf   # REQUIRED — the leader arm's URDF (the follower's kind)

interface: arm                          # REQUIRED: arm | mouse — the operator's device (paper Sec. II-A)

leader:                                 # the leader arm's controller, with interface arm (docs/protocols.md §1)
  address: 172.16.1.2                   # REQUIRED with interface arm [IPv4]
  port: 47100                           # [TCP port] 1–65535
  local_address: 0.0.0.0                # [IPv4] — where this side's UDP socket binds
  local_udp_port: 0                     # [UDP port] 0–65535, 0: ephemeral — where the arm streams states
  announce_udp_port: 0                  # [UDP port] 0–65535, 0: the bound one — the state port told to the arm
  arm_udp_port: 0                       # [UDP port] 0–65535, 0: the one the arm announces
  connect_timeout_ms: 1000              # [ms] 10–60000
  request_timeout_ms: 1000              # [ms] 10–60000
  first_state_timeout_ms: 1000          # [ms] 10–60000
  period_ms: 1                          # [ms] 0.1–100 — the arm's cycle
  lost_state_limit: 20                  # [periods] 2–1000 — missing states in a row that are a lost link

mouse:                                  # the 3D mouse, with interface mouse: a device path, or USB ids
  # device: /dev/input/by-id/usb-3Dconnexion_SpaceMouse_Compact-event-if00   # [absolute path] instead of the ids
  vendor: 0x256f                        # [USB id] 0–0xffff — 3Dconnexion
  product: 0xc635                       # [USB id] 0–0xffff — SpaceMouse Compact
  grab: false                           # true | false — exclusive: no other reader sees the events
  reopen_period_ms: 500                 # [ms] 10–60000 — retry after an unplug
  poll_period_ms: 5                     # [ms] 1–1000 — the reader publishes at least this often
  silence_timeout_ms: 100               # [ms] 1–10000 — an axis without events reads 0 after this
  nominal_counts: 350                   # [counts] (0, 32767] — an ABS device's half range is scaled to this

# keys: none                            # instead of the mapping below: no keyboard (a machine without input
#                                       # devices, e.g. a CI host): the station stays in control.initial_mode,
#                                       # engages at start-up, and SIGUSR1 is its engage key
keys:                                   # REQUIRED: the mode keys (both interfaces): device, or vendor and product; or none
  device: /dev/input/by-id/usb-Your_Keyboard-event-kbd   # [absolute path] (or vendor: and product: [USB ids])
  grab: false                           # true | false
  reopen_period_ms: 500                 # [ms] 10–60000
  poll_period_ms: 5                     # [ms] 1–1000
  codes:                                # [KEY_* code] each 1–0x2ff, distinct (linux/input-event-codes.h)
    locomotion: 38                      # KEY_L — selects locomotion
    manipulation: 50                    # KEY_M — selects manipulation
    motion_mode: 57                     # KEY_SPACE — toggles translation / rotation
    engage: 18                          # KEY_E — re-engages after the link or the robot recovered

link:                                   # the station's end of the link (docs/protocols.md §4)
  local_address: 0.0.0.0                # [IPv4]
  local_port: 47220                     # REQUIRED [UDP port] 1–65535 — the robot's link.peer_port
  peer_address: 192.168.10.2            # REQUIRED [IPv4] — the robot
  peer_port: 47210                      # REQUIRED [UDP port] 1–65535 — the robot's link.local_port
  key_file: /etc/teleloco/link.key     # REQUIRED [path] — the link's pre-shared key, the same file as the robot's;
                                        #   mode 0600 (teleloco keygen writes one; docs/deployment.md)
  max_drain: 64                         # [datagrams] 1–4096
  hold_ms: 20                           # [ms] 2–1000 — T1: older statuses, the station holds
  lost_ms: 200                          # [ms] > hold_ms, ≤ 10000 — T2: the link is lost

control:
  initial_mode: locomotion              # locomotion | manipulation — the control mode at start-up (kept without keys)
  mouse_axes:                           # the motion axis processor (paper Sec. II-A-1)
    full_scale: 350                     # [counts] (0, 32767] — full deflection (some units reach ±500)
    dead_band: [5, 5, 5, 5, 5, 5]       # [% of full scale] each [0, 100) — rest offsets vanish
    window: 10                          # [samples] 1–64 — the moving average
  mouse_mapping:
    base_max: {x: 0.5, y: 0.5, yaw: 0.6}  # [m/s, m/s, rad/s] each (0, 10] — the base at 100 %
    step_translation: 0.004             # [m] (0, 0.1) — tip translation per 50 Hz sample at 100 %
    step_rotation: 0.02                 # [rad] (0, 0.5) — tip rotation per sample at 100 %
  leader_impedance:                     # eqs. 2–3
    stiffness: [400, 400, 400, 30, 30, 30]   # [N/m ×3, N·m/rad ×3] each (0, 10000] — K_d
    damping: [40, 40, 40, 2, 2, 2]           # [N·s/m ×3, N·m·s/rad ×3] each 0–1000 — B_d
    nullspace_stiffness: [10, 10, 10, 10, 10, 10, 10]   # [N·m/rad] each 0–1000 — K_n
    nullspace_damping: [1, 1, 1, 1, 1, 1, 1]            # [N·m·s/rad] each 0–100 — B_n
    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]   # REQUIRED with interface arm [rad] within the URDF's limits — the ergonomic posture q_n,d
    ramp_time_ms: 1000                  # [ms] 1–10000 — the impedance fades in / out at a mode switch
  leader_torque_rate_max: 1000.0        # [N·m/s] (0, 100000] — the leader's safety stage
  handle_planner:                       # handle displacement → base twist
    dead_zone: [0.01, 0.01, 0.01]       # [m] each 0–0.5
    full_scale: [0.08, 0.08, 0.08]      # [m] each (dead_zone, 1] — the displacement giving the maximum
    maximum: {x: 0.5, y: 0.5, yaw: 0.6} # [m/s, m/s, rad/s] each (0, 10]
  # pivot:                              # absent: the leader's tip at nullspace_posture (as teleloco sim)
  #   position: [0.3, 0.0, 0.5]         # [m] each ±2, leader root frame
  #   rotation: [3.14159, 0.0, 0.0]     # [rad] each ±π, R_x R_y R_z
  alignment: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # [1] a rotation — leader root axes → follower arm root axes
  scale: 1.0                            # [1] (0, 10] — follower motion per handle motion
  stale_timeout_ms: 50                  # [ms] 2–1000 — older operator input is a fault
  overrun_limit: 5                      # [ticks] 0–1000 — late ticks in a row tolerated (late: > 1.5 ms since the last while the leader streamed on)

realtime:                               # the control thread (docs/deployment.md)
  policy: required                      # required | best-effort — required: refuse to start unless the kernel is PREEMPT_RT and SCHED_FIFO and memory locking are permitted (the systemd unit grants both)
  priority: 80                          # [SCHED_FIFO priority] 1–99
  cpu: -1                               # [CPU] -1–1023 — the control thread's CPU (-1: not pinned; on a tuned box e.g. 1 with isolcpus=1); the other threads move to the other CPUs
  stack_kib: 512                        # [KiB] 16–4096 — the control thread's stack, pre-faulted
  heap_mib: 64                          # [MiB] 0–4096 — heap pre-faulted and kept for the process

time:
  time_scale: 1.0                       # [× real time] (0, 1] — the same in the three files

log: station.csv                        # [path, relative to --out] — the station's status log
status_line: true                       # true | false — a terminal status line for the operator
duration_s: 0                           # [s] 0–1e7, 0: until SIGINT / SIGTERM
