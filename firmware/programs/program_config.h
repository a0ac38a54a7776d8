#pragma once
/// @file program_config.h
/// What each deployed program is configured with — `teleloco robot`, `teleloco station`,
/// `teleloco world` — read once at start-up from YAML (config/hil/*.yaml for hardware-in-the-loop,
/// config/templates/*.yaml for a real robot). Every key has a unit and a range; a bad file is a
/// ConfigError naming the file, the key and the reason, and nothing starts.
///
/// Times are given in the files in milliseconds (keys ending in _ms) and held here in ns; the keys,
/// their units, ranges and defaults are in config/templates/*.yaml, the rules in
/// docs/configuration.md.

#include <cstdint>
#include <string>

#include "control/hqp/stack_config.h"
#include "firmware/teleop/teleop_settings.h"
#include "hal/linux/cia402_base.h"
#include "hal/linux/evdev_input.h"
#include "hal/linux/realtime_setup.h"
#include "hal/linux/udp_arm.h"
#include "hal/linux/udp_link.h"
#include "sim_hal/devices/arm_server.h"
#include "sim_hal/devices/cia402_drives.h"
#include "sim_hal/devices/uinput_devices.h"

namespace teleloco::programs {

/// How the three programs share time (docs/hil.md): each runs its own clock at `time_scale`
/// times real time — 1 on a real robot; below 1 in an emulated guest that cannot keep 1 kHz.
/// The same value must be in the three files (the world checks the arms' pace against it).
struct TimeSettings {
  double time_scale = 1.0;  ///< (0, 1]
};

struct RobotConfig {
  std::string source;            ///< the file it was read from (for messages)
  std::string urdf;              ///< the follower's model (path, relative to the file's folder)
  std::string stack;             ///< the follower's HQP stack file (likewise); the loader reads it
                                 ///< against the model into control.stack (loadStackSettings)
  exec::RobotSettings control;   ///< control: gains, bounds, limits, supervision, the stack
  hal::UdpArmSettings arm;       ///< the follower arm (name "follower arm")
  std::string can_interface = "vcan0";
  hal::Cia402BaseSettings base;  ///< the four drives
  hal::UdpLinkSettings link;     ///< the robot's end of the station link (name "robot link")
  hal::RealtimeSettings realtime;///< SCHED_FIFO, memory locking, the CPU (docs/deployment.md)
  TimeSettings time;
  std::string log = "robot.csv"; ///< telemetry, relative to --out
  double duration = 0.0;         ///< [s] stop after this long; 0: until SIGINT / SIGTERM
};

struct StationConfig {
  std::string source;
  std::string urdf;                    ///< the leader's model (the same arm kind)
  exec::StationSettings control;       ///< interface, mappings, leader impedance, supervision;
                                       ///< pivot: as given, else the leader's tip at
                                       ///< leader_impedance.nullspace_posture (as teleloco sim)
  hal::UdpArmSettings leader;          ///< with interface arm (name "leader arm")
  hal::EvdevMouseSettings mouse;       ///< with interface mouse
  hal::EvdevKeyboardSettings keys;     ///< mode keys and the engage key (both interfaces)
  /// false (`keys: none`): no keyboard; the station stays in control.initial_mode and its engage
  /// key is SIGUSR1 (a machine without input devices, e.g. a CI host; a remote engage button).
  bool keyboard = true;
  hal::UdpLinkSettings link;           ///< the station's end (name "station link")
  hal::RealtimeSettings realtime;      ///< as the robot's
  TimeSettings time;
  std::string log = "station.csv";     ///< the station's status log, relative to --out
  bool status_line = true;             ///< a terminal status line for the operator
  double duration = 0.0;               ///< [s]; 0: until SIGINT / SIGTERM
};

struct WorldConfig {
  std::string source;
  std::string urdf;                     ///< both arms' model
  sim::ArmServerSettings follower_arm;  ///< the follower's arm protocol server
  sim::ArmServerSettings leader_arm;    ///< the leader's (with the arm interface)
  std::string can_interface = "vcan0";
  sim::Cia402Settings drives;           ///< must match the robot's base settings
  sim::UinputMouseSettings mouse;       ///< the virtual 3D mouse (mouse interface)
  sim::UinputKeyboardSettings keys;     ///< the virtual keyboard (both interfaces)
  /// false (`uinput: false`): neither virtual device (a kernel without uinput); the arm
  /// interface only, with a station without keys.
  bool uinput = true;
  TimeSettings time;
  /// Short variants for CI (issue #10 §4): fewer turns of the path, a shorter minute, the base
  /// starting closer. 1: the paper's experiments.
  double path_turns = 5.0;              ///< (0, 5]
  double target_seconds = 60.0;         ///< (0, 60]
  double approach_scale = 1.0;          ///< (0, 1]: the base's start distance from the task
  /// How long the world waits for both controllers to take the arms, on its own clock (time_scale
  /// applies: the controllers' bring-ups run on scaled clocks too) [s].
  double connect_timeout = 30.0;
};

/// Each reads the file at path, resolves relative paths against the file's folder (and checks the
/// files exist), parses the URDF, and checks every value (the settings' own validate() included).
/// Throws ConfigError("<path>: <key>: <reason>"), e.g. "robot.yaml: base.nodes[2]: node id 1 is
/// base.nodes[0] as well"; a YAML syntax error names the line ("<path>: line 7, column 3: …").
RobotConfig loadRobotConfig(const std::string& path);
StationConfig loadStationConfig(const std::string& path);
WorldConfig loadWorldConfig(const std::string& path);

/// The same from YAML text (tests); `source` names it and relative paths resolve against `folder`.
RobotConfig parseRobotConfig(const std::string& yaml, const std::string& source, const std::string& folder);
StationConfig parseStationConfig(const std::string& yaml, const std::string& source, const std::string& folder);
WorldConfig parseWorldConfig(const std::string& yaml, const std::string& source, const std::string& folder);

}  // namespace teleloco::programs
