# teleloco robot — template for a real robot. Copy it, set the REQUIRED keys, delete what you keep
# at its default. Every key is listed as `key: default  # [unit] range — why`; an unknown key, a
# value out of range or a missing required key stops the program before anything starts
# (docs/configuration.md). Relative paths resolve against this file's folder; times are in ms
# (keys ending _ms) unless the key says _s.

model:
  urdf: ../../models/panda/panda.urdf   # REQUIRED — the follower arm's URDF (an existing file)
  stack: ../follower_stack.yaml         # REQUIRED — the follower's HQP stack (an existing file, config/follower_stack.yaml's format)

arm:                                    # the follower arm's controller (docs/protocols.md §1)
  address: 172.16.0.2                   # REQUIRED [IPv4] — the arm controller
  port: 47100                           # [TCP port] 1–65535 — the arm's request port
  local_address: 0.0.0.0                # [IPv4] — where this side's UDP socket binds (0.0.0.0: every interface)
  local_udp_port: 0                     # [UDP port] 0–65535, 0: ephemeral — where the arm streams states
  announce_udp_port: 0                  # [UDP port] 0–65535, 0: the bound one — the state port told to the arm (behind a relay / NAT)
  arm_udp_port: 0                       # [UDP port] 0–65535, 0: the one the arm announces — where commands go
  connect_timeout_ms: 1000              # [ms] 10–60000 — TCP connect and the arm's ConnectReply
  request_timeout_ms: 1000              # [ms] 10–60000 — a request's reply (start/stop torque control)
  first_state_timeout_ms: 1000          # [ms] 10–60000 — the first state in torque control
  period_ms: 1                          # [ms] 0.1–100 — the arm's cycle
  lost_state_limit: 20                  # [periods] 2–1000 — missing states in a row that are a lost link

base:                                   # the four CiA 402 wheel drives (docs/protocols.md §2)
  can_interface: can0                   # REQUIRED [name] ≤ 15 characters — the SocketCAN interface
  nodes: [1, 2, 3, 4]                   # [node id] each 1–127, distinct — front-left, front-right, rear-left, rear-right
  controller_node: 127                  # [node id] 1–127, not a drive's — this side's heartbeat producer
  mode: profile_velocity                # profile_velocity | cyclic_sync_velocity — pv ramps in the drive; csv follows each frame (with SYNC)
  cycle_ms: 5                           # [ms] 1–100 — the wheel command period
  bit_rate: 1000000                     # [bit/s] 10000–1000000 — the bus's rate (set with `ip link`), for the bus load check
  max_bus_load: 0.6                     # [1] 0.05–0.9 — the set-up is refused above this worst-case load
  gear_ratio: 20.0                      # [motor rev per wheel rev] 0.01–1000 — the gearbox
  encoder_counts_per_rev: 4096          # [counts] 1–1e7 — per motor revolution (velocity unit: counts/s)
  wheel_acceleration: 40.0              # [rad/s²] 0.1–1000 — the drives' profile ramp
  quick_stop_deceleration: 80.0         # [rad/s²] 0.1–1000 — the safe state's ramp
  quick_stop_option: 2                  # [0x605A] 0–8 — what quick stop does (2: ramp, then disable)
  max_wheel_speed: 20.0                 # [rad/s] 0.1–200 — commands are clamped to it
  drive_heartbeat_ms: 50                # [ms] 1–10000 — each drive's heartbeat (0x1017)
  controller_heartbeat_ms: 20           # [ms] 1–10000 — this side's heartbeat
  consumer_time_ms: 100                 # [ms] 1–65535, ≥ 2 × controller_heartbeat_ms — a drive stops after this silence (0x1016)
  heartbeat_timeout_ms: 150             # [ms] 1.5 × drive_heartbeat_ms–60000 — a drive's missing heartbeat is a fault
  stale_timeout_ms: 50                  # [ms] 2 × cycle_ms–10000 — no feedback (TPDO1) from a drive is a fault
  boot_timeout_ms: 2000                 # [ms] 10–60000 — every drive's boot-up after the NMT reset
  sdo_timeout_ms: 100                   # [ms] 1–10000 — one SDO transfer of the configuration
  state_timeout_ms: 400                 # [ms] 1–10000 — one power-state transition

link:                                   # the robot's end of the station link (docs/protocols.md §4)
  local_address: 0.0.0.0                # [IPv4] — where the link socket binds
  local_port: 47210                     # REQUIRED [UDP port] 1–65535 — the station's link.peer_port
  peer_address: 192.168.10.1            # REQUIRED [IPv4] — the station
  peer_port: 47220                      # REQUIRED [UDP port] 1–65535 — the station's link.local_port
  key_file: /etc/teleloco/link.key     # REQUIRED [path] — the link's pre-shared key, the same file as the station's;
                                        #   mode 0600 (teleloco keygen writes one; docs/deployment.md)
  max_drain: 64                         # [datagrams] 1–4096 — read per tick at most
  hold_ms: 20                           # [ms] 2–1000 — T1: older commands, the robot holds
  lost_ms: 200                          # [ms] > hold_ms, ≤ 10000 — T2: the link is lost (safe state)

control:
  manipulability: true                  # true | false — the manipulability task (eq. 15) on
  impedance:                            # the follower's joint impedance (paper Sec. II-E)
    stiffness: [600, 600, 600, 600, 250, 150, 50]    # [N·m/rad] each (0, 10000] — K
    damping: [50, 50, 50, 50, 30, 25, 15]            # [N·m·s/rad] each 0–1000 — D
    torque_rate_max: 1000.0                          # [N·m/s] (0, 100000] — the safety stage's rate limit (the arm's own)
    max_joint_lag: [0.06, 0.06, 0.06, 0.06, 0.02, 0.03, 0.1]   # [rad] each (0, 1] — q_d stays this close to q (no wind-up)
  reference_bounds:                     # the tip reference stays this close to the tip (no wind-up)
    position: 0.05                      # [m] (0, 1]
    rotation: 0.3                       # [rad] (0, 3.14]
  geometry:                             # the mecanum base
    wheel_radius: 0.12                  # [m] (0, 1]
    half_length: 0.2225                 # [m] (0, 5] — wheel centres at x = ±half_length
    half_width: 0.2045                  # [m] (0, 5] — wheel centres at y = ±half_width
  base_limits:                          # the commanded base twist
    v_max: {x: 1.0, y: 1.0, yaw: 1.0}   # [m/s, m/s, rad/s] each (0, 10]
    a_max: {x: 1.0, y: 1.0, yaw: 1.5}   # [m/s², m/s², rad/s²] each (0, 100]
    wheel_speed_max: 20.0               # [rad/s] (0, base.max_wheel_speed] — saturation that keeps the direction
  base_start: {x: 0.0, y: 0.0, yaw: 0.0}  # [m, m, rad] x, y ±1000, yaw ±π — odometry's initial pose
  stale_timeout_ms: 50                  # [ms] 2–1000 — older device state is a fault
  overrun_limit: 5                      # [ticks] 0–1000 — late ticks in a row tolerated (late: > 1.5 ms since the last while the arm streamed on)

realtime:                               # the control thread (docs/deployment.md)
  policy: required                      # required | best-effort — required: refuse to start unless the kernel is PREEMPT_RT and SCHED_FIFO and memory locking are permitted (the systemd unit grants both)
  priority: 80                          # [SCHED_FIFO priority] 1–99
  cpu: -1                               # [CPU] -1–1023 — the control thread's CPU (-1: not pinned; on a tuned box e.g. 1 with isolcpus=1); the other threads move to the other CPUs
  stack_kib: 512                        # [KiB] 16–4096 — the control thread's stack, pre-faulted
  heap_mib: 64                          # [MiB] 0–4096 — heap pre-faulted and kept for the process

time:
  time_scale: 1.0                       # [× real time] (0, 1] — 1 on a real robot; the same in the three files

log: robot.csv                          # [path, relative to --out] — the telemetry
duration_s: 0                           # [s] 0–1e7, 0: until SIGINT / SIGTERM
