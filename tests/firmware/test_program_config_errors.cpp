// The start-up configuration of `teleloco robot`, `station` and `world`: every kind of bad input
// is an error naming the file, the key path and the reason; a syntax error names the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "firmware/programs/program_config.h"
#include "tests/firmware/program_config_files.h"

namespace teleloco::programs {
namespace {

/// One bad input: the shipped file with `from` replaced by `to` must fail with `fragment`
/// (which carries the key path and the reason).
struct Bad {
  std::string from;
  std::string to;
  std::string fragment;
};

template <class Parse>
void expectErrors(const std::string& file, Parse parse, const std::vector<Bad>& table) {
  const std::string shipped = readText(kHil + "/" + file);
  ASSERT_FALSE(shipped.empty()) << file;
  for (const Bad& bad : table) {
    std::string text = shipped;
    const auto at = text.find(bad.from);
    ASSERT_NE(at, std::string::npos) << file << ": " << bad.from;
    text.replace(at, bad.from.size(), bad.to);
    try {
      parse(text, file, kHil);
      ADD_FAILURE() << file << " accepted: " << bad.to;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file + ": ", 0), 0u) << what;  // the file first
      EXPECT_NE(what.find(bad.fragment), std::string::npos) << "expected: " << bad.fragment << "\n     got: " << what;
    }
  }
}

/// A YAML syntax error, `offset` lines below the line of `from`, is named by that line.
template <class Parse>
void expectSyntaxError(const std::string& file, Parse parse, const std::string& from, const std::string& to,
                       int offset = 0) {
  std::string text = readText(kHil + "/" + file);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  const auto line = 1 + offset + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  text.replace(at, from.size(), to);
  try {
    parse(text, file, kHil);
    ADD_FAILURE() << "accepted: " << to;
  } catch (const ConfigError& e) {
    const std::string expected = file + ": line " + std::to_string(line) + ", column ";
    EXPECT_EQ(std::string(e.what()).rfind(expected, 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid YAML"), std::string::npos) << e.what();
  }
}

// --- bad inputs, each named

const auto kParseRobot = [](const std::string& t, const std::string& s, const std::string& f) {
  return parseRobotConfig(t, s, f);
};
const auto kParseStation = [](const std::string& t, const std::string& s, const std::string& f) {
  return parseStationConfig(t, s, f);
};
const auto kParseWorld = [](const std::string& t, const std::string& s, const std::string& f) {
  return parseWorldConfig(t, s, f);
};

TEST(ProgramConfig, BadRobotInputsAreNamed) {
  const std::string urdf = "  urdf: ../../models/panda/panda.urdf\n";
  const std::string log = "log: robot.csv\n";
  const std::string control = log + "control:\n";
  expectErrors("robot.yaml", kParseRobot, {
      // required
      {urdf, "", "robot.yaml: model.urdf: missing"},
      {"  stack: ../follower_stack.yaml\n", "", "robot.yaml: model.stack: missing"},
      {"  can_interface: vcan0\n", "", "robot.yaml: base.can_interface: missing"},
      {"arm:\n  address: 127.0.0.1\n", "arm:\n", "robot.yaml: arm.address: missing"},
      {"  peer_address: 127.0.0.1\n", "", "robot.yaml: link.peer_address: missing"},
      {"  peer_port: 47220\n", "", "robot.yaml: link.peer_port: missing"},
      {"  key_file: link.key                # written by toolchain/hil-run.sh (teleloco keygen) if missing\n", "",
       "robot.yaml: link.key_file: missing"},
      {"key_file: link.key", "key_file: no-such.key", "robot.yaml: link.key_file: 'no-such.key' does not exist"},
      {"key_file: link.key", "key_file: robot.yaml", "lets its group or others in (chmod 600 it)"},
      // paths
      {"urdf: ../../models/panda/panda.urdf", "urdf: ../../models/panda/nothing.urdf",
       "robot.yaml: model.urdf: '../../models/panda/nothing.urdf' does not exist (looked for " + kSource +
           "/models/panda/nothing.urdf)"},
      {"urdf: ../../models/panda/panda.urdf", "urdf: ../../models", "model.urdf: '../../models' is not a file"},
      {"urdf: ../../models/panda/panda.urdf", "urdf: world.yaml", "model.urdf: "},  // not a URDF
      {"stack: ../follower_stack.yaml", "stack: world.yaml", "robot.yaml: model.stack: "},
      // unknown keys and wrong types
      {"cycle_ms: 5", "cycle: 5", "robot.yaml: base.cycle: unknown key"},
      {"log: robot.csv", "logs: robot.csv", "robot.yaml: logs: unknown key"},
      {"cycle_ms: 5", "cycle_ms: 5\n  cycle_ms: 6", "robot.yaml: base.cycle_ms: given twice"},
      {"cycle_ms: 5", "cycle_ms: fast", "robot.yaml: base.cycle_ms: 'fast' is not a number"},
      {"cycle_ms: 5", "cycle_ms: .nan", "robot.yaml: base.cycle_ms: must be finite"},
      {"duration_s: 0", "duration_s: [1]", "robot.yaml: duration_s: expected a number, got a list"},
      {"controller_node: 127", "controller_node: 12.5", "robot.yaml: base.controller_node: expected an integer, got '12.5'"},
      {"policy: best-effort", "policy: soft", "robot.yaml: realtime.policy: "},
      {"cpu: -1", "cpu: -2", "robot.yaml: realtime.cpu: "},
      {"cpu: -1", "cpu: -1\n  priority: 100", "robot.yaml: realtime.priority: "},
      {"cpu: -1", "cpu: -1\n  stack_kib: 8", "robot.yaml: realtime.stack_kib: "},
      {"log: robot.csv", "log: robot.csv\ncontrol: 5", "robot.yaml: control: expected a mapping, got '5'"},
      {"nodes: [1, 2, 3, 4]", "nodes: [1, 2, 3]", "robot.yaml: base.nodes: expected a list of 4 integers, got 3"},
      {"log: robot.csv", "log: /tmp/robot.csv", "robot.yaml: log: must be relative"},
      {log, control + "  manipulability: yes\n", "robot.yaml: control.manipulability: expected true or false, got 'yes'"},
      // The reader's range is the controller's own: 1 ms used to pass here and fail later, unnamed.
      {log, control + "  stale_timeout_ms: 1\n", "robot.yaml: control.stale_timeout_ms: must be in [2, 1000] ms, got 1"},
      // out of range, with the unit
      {"cycle_ms: 5", "cycle_ms: 0.5", "robot.yaml: base.cycle_ms: must be in [1, 100] ms, got 0.5"},
      {"nodes: [1, 2, 3, 4]", "nodes: [1, 2, 3, 128]", "robot.yaml: base.nodes[3]: must be in [1, 127], got 128"},
      {"port: 47100", "port: 70000", "robot.yaml: arm.port: must be in [1, 65535], got 70000"},
      {"peer_port: 47220", "peer_port: 0", "robot.yaml: link.peer_port: must be in [1, 65535]"},
      {"time_scale: 1.0", "time_scale: 0", "robot.yaml: time.time_scale: must be in (0, 1] × real time, got 0"},
      {"time_scale: 1.0", "time_scale: 1.5", "robot.yaml: time.time_scale: must be in (0, 1] × real time, got 1.5"},
      {"hold_ms: 20", "hold_ms: 1", "robot.yaml: link.hold_ms: must be in [2, 1000] ms, got 1"},
      {log, control + "  impedance:\n    stiffness: [600, 600, 600, 600, 250, 150, -1]\n",
       "robot.yaml: control.impedance.stiffness[6]: must be in (0, 10000] N·m/rad, got -1"},
      {log, control + "  reference_bounds: {position: 2}\n",
       "robot.yaml: control.reference_bounds.position: must be in (0, 1] m, got 2"},
      {log, control + "  base_limits: {v_max: {yaw: 20}}\n",
       "robot.yaml: control.base_limits.v_max.yaw: must be in (0, 10] rad/s, got 20"},
      {log, control + "  overrun_limit: -1\n", "robot.yaml: control.overrun_limit: must be in [0, 1000] ticks, got -1"},
      // addresses and names
      {"address: 127.0.0.1\n  port: 47100", "address: 127.0.0.256\n  port: 47100",
       "robot.yaml: arm.address: '127.0.0.256' is not an IPv4 address"},
      {"peer_address: 127.0.0.1", "peer_address: robot.local",
       "robot.yaml: link.peer_address: 'robot.local' is not an IPv4 address"},
      {"can_interface: vcan0", "can_interface: a_very_long_can_name", "robot.yaml: base.can_interface: 'a_very_long_can_name' is not"},
      {"mode: profile_velocity", "mode: velocity",
       "robot.yaml: base.mode: 'velocity' is not one of profile_velocity, cyclic_sync_velocity"},
      // relations between keys
      {"hold_ms: 20", "hold_ms: 300", "robot.yaml: link.lost_ms: T2 (lost_ms, 200 ms) must be greater than T1 (hold_ms, 300 ms)"},
      {"lost_ms: 200", "lost_ms: 20", "robot.yaml: link.lost_ms: T2 (lost_ms, 20 ms) must be greater than T1"},
      {"nodes: [1, 2, 3, 4]", "nodes: [1, 2, 1, 4]", "robot.yaml: base.nodes[2]: node id 1 is base.nodes[0] as well"},
      {"controller_node: 127", "controller_node: 3", "robot.yaml: base.controller_node: node id 3 is base.nodes[2] as well"},
      {"cycle_ms: 5", "cycle_ms: 5\n  consumer_time_ms: 30",
       "robot.yaml: base.consumer_time_ms: must be at least twice controller_heartbeat_ms (20 ms), got 30 ms"},
      {"cycle_ms: 5", "cycle_ms: 5\n  heartbeat_timeout_ms: 60",
       "robot.yaml: base.heartbeat_timeout_ms: must be at least 1.5 × drive_heartbeat_ms (50 ms), got 60 ms"},
      {"cycle_ms: 5", "cycle_ms: 30", "robot.yaml: base.stale_timeout_ms: must be at least twice cycle_ms (30 ms)"},
      {"cycle_ms: 5", "cycle_ms: 1\n  bit_rate: 125000", "robot.yaml: base.max_bus_load: the worst-case bus load"},
      {"local_port: 47210", "local_port: 47120", "robot.yaml: link.local_port: 47120 is arm.local_udp_port as well"},
      {log, control + "  base_limits: {wheel_speed_max: 30}\n",
       "robot.yaml: control.base_limits.wheel_speed_max: must not exceed base.max_wheel_speed (20 rad/s"},
  });
  expectSyntaxError("robot.yaml", kParseRobot, "  cycle_ms: 5\n", "  cycle_ms: 5: 6\n");
}

TEST(ProgramConfig, BadStationInputsAreNamed) {
  const std::string control = "control:\n";
  // The whole keys mapping, up to the link.
  const std::string shipped = readText(kHil + "/station.yaml");
  const auto keys_at = shipped.find("keys:\n");
  const std::string keys = shipped.substr(keys_at, shipped.find("link:\n") - keys_at);
  expectErrors("station.yaml", kParseStation, {
      // required
      {"  urdf: ../../models/panda/panda.urdf\n", "", "station.yaml: model.urdf: missing"},
      {"interface: arm\n", "", "station.yaml: interface: missing"},
      {"  address: 127.0.0.1\n  port: 47101\n", "  port: 47101\n", "station.yaml: leader.address: missing"},
      {"    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]\n", "    ramp_time_ms: 500\n",
       "station.yaml: control.leader_impedance.nullspace_posture: missing"},
      {"  vendor: 0x0000\n  product: 0x0000\n", "", "station.yaml: keys.device: missing"},
      {"  vendor: 0x0000\n  product: 0x0000\n", "  vendor: 0x0000\n", "station.yaml: keys.product: missing"},
      {"  local_port: 47220\n", "", "station.yaml: link.local_port: missing"},
      // unknown keys, wrong types, names
      {"interface: arm", "interface: joystick", "station.yaml: interface: 'joystick' is not one of arm, mouse"},
      {"status_line: false", "status_line: 1", "station.yaml: status_line: expected true or false, got '1'"},
      {"status_line: false", "statusline: false", "station.yaml: statusline: unknown key"},
      {"  vendor: 0x0000\n  product: 0x0000\n", "  vendor: 0x0000\n  product: 0x0000\n  device: /dev/input/event3\n",
       "station.yaml: keys.device: give either device or vendor and product, not both"},
      {"  vendor: 0x0000\n  product: 0x0000\n", "  device: input/event3\n",
       "station.yaml: keys.device: must be an absolute path"},
      {"engage: 18", "enage: 18", "station.yaml: keys.codes.enage: unknown key"},
      {"    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]", "    nullspace_posture: [0.0, 0.2, 0.0]",
       "station.yaml: control.leader_impedance.nullspace_posture: expected a list of 7 numbers, got 3"},
      // out of range
      {"vendor: 0x256f", "vendor: 0x1256f", "station.yaml: mouse.vendor: must be in [0, 65535] (USB vendor id), got 75119"},
      {"motion_mode: 57", "motion_mode: 1000", "station.yaml: keys.codes.motion_mode: must be in [1, 767] (a KEY_* code), got 1000"},
      {"port: 47101", "port: 0", "station.yaml: leader.port: must be in [1, 65535]"},
      {"local_udp_port: 47121", "local_udp_port: 65536", "station.yaml: leader.local_udp_port: must be in [0, 65535], got 65536"},
      {"lost_ms: 200", "lost_ms: 20000", "station.yaml: link.lost_ms: must be in [2, 10000] ms, got 20000"},
      {control, control + "  mouse_axes: {dead_band: [5, 5, 5, 100, 5, 5]}\n",
       "station.yaml: control.mouse_axes.dead_band[3]: must be in [0, 100) % of full scale, got 100"},
      {control, control + "  mouse_axes: {window: 65}\n", "station.yaml: control.mouse_axes.window: must be in [1, 64] samples, got 65"},
      {control, control + "  mouse_mapping: {step_translation: 0.1}\n",
       "station.yaml: control.mouse_mapping.step_translation: must be in (0, 0.1) m, got 0.1"},
      {control, control + "  scale: 0\n", "station.yaml: control.scale: must be in (0, 10]"},
      {"    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]", "    nullspace_posture: [0.0, 0.2, 0.0, 0.0, 0.0, 2.4, 0.785]",
       "station.yaml: control.leader_impedance.nullspace_posture[3]: must be within the joint's limits [-3.0718, -0.0698] rad"},
      // relations between keys
      {"motion_mode: 57", "motion_mode: 38", "station.yaml: keys.codes.motion_mode: key code 38 is keys.codes.locomotion as well"},
      {"hold_ms: 20", "hold_ms: 200", "station.yaml: link.lost_ms: T2 (lost_ms, 200 ms) must be greater than T1 (hold_ms, 200 ms)"},
      {"local_port: 47220", "local_port: 47121", "station.yaml: link.local_port: 47121 is leader.local_udp_port as well"},
      {control, control + "  alignment: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n",
       "station.yaml: control.alignment: must be a rotation: its determinant is −1"},
      {control, control + "  alignment: [[1, 0, 0], [0, 1, 0], [0, 0.5, 0.5]]\n",
       "station.yaml: control.alignment: must be a rotation: its rows are not orthonormal"},
      {control, control + "  alignment: [[1, 0, 0], [0, 1, 0]]\n", "station.yaml: control.alignment: expected 3 rows"},
      {control, control + "  alignment: [[1, 0, 0], [0, 1, 0], [0, 0]]\n",
       "station.yaml: control.alignment[2]: expected a list of 3 numbers, got 2"},
      {control, control + "  handle_planner: {dead_zone: [0.01, 0.1, 0.01]}\n",
       "station.yaml: control.handle_planner.full_scale[1]: must be greater than dead_zone[1] (0.1 m), got 0.08"},
      {control, control + "  pivot: {rotation: [0, 0, 0]}\n", "station.yaml: control.pivot.position: missing"},
      // a station without keys, its initial mode
      {keys, "keys: nothing\n",
       "station.yaml: keys: expected the mode keys' device (a mapping: device, or vendor and product) or none, got "
       "'nothing'"},
      {keys, "keys: [none]\n", "station.yaml: keys: expected a mapping"},
      {keys, "keys:\n", "station.yaml: keys: missing"},
      {control, control + "  initial_mode: walking\n",
       "station.yaml: control.initial_mode: 'walking' is not one of locomotion, manipulation"},
      {control, control + "  initial_mode: 1\n", "station.yaml: control.initial_mode: '1' is not one of"},
  });
  expectSyntaxError("station.yaml", kParseStation, "interface: arm\n", "interface: arm: mouse\n");
}

TEST(ProgramConfig, BadWorldInputsAreNamed) {
  expectErrors("world.yaml", kParseWorld, {
      {"  urdf: ../../models/panda/panda.urdf\n", "", "world.yaml: model.urdf: missing"},
      {"  port: 47100\n", "", "world.yaml: follower_arm.port: missing"},
      {"  can_interface: vcan0\n", "", "world.yaml: drives.can_interface: missing"},
      {"udp_port: 47110", "udp_prot: 47110", "world.yaml: follower_arm.udp_prot: unknown key"},
      {"port: 47101", "port: 47100", "world.yaml: leader_arm.port: 47100 is follower_arm.port as well"},
      {"udp_port: 47111", "udp_port: 47110", "world.yaml: leader_arm.udp_port: 47110 is follower_arm.udp_port as well"},
      {"address: 127.0.0.1\n  port: 47101", "address: 0.0.0.0\n  port: 47100", "world.yaml: leader_arm.port: 47100 is"},
      {"address: 127.0.0.1", "address: 127.0.0", "world.yaml: follower_arm.address: '127.0.0' is not an IPv4 address"},
      {"udp_port: 47110", "udp_port: 47110\n  tau_max: [87, 87, 87, 87, 12, 12, 0]",
       "world.yaml: follower_arm.tau_max[6]: must be in (0, 1000] N·m, got 0"},
      {"udp_port: 47110", "udp_port: 47110\n  lost_command_limit: 1",
       "world.yaml: follower_arm.lost_command_limit: must be in [2, 1000] cycles, got 1"},
      {"nodes: [1, 2, 3, 4]", "nodes: [1, 2, 3, 3]", "world.yaml: drives.nodes[3]: node id 3 is drives.nodes[2] as well"},
      {"gear_ratio: 20.0", "gear_ratio: 0", "world.yaml: drives.gear_ratio: must be in [0.01, 1000] motor rev per wheel rev, got 0"},
      {"axes: relative", "axes: rel", "world.yaml: mouse.axes: 'rel' is not one of relative, absolute"},
      {"product: 0xc635", "product: 0xc635\n  name: " + std::string(80, 'x'), "world.yaml: mouse.name: at most 79 characters"},
      {"engage: 18", "engage: 38", "world.yaml: keys.codes.engage: key code 38 is keys.codes.locomotion as well"},
      {"path_turns: 5", "path_turns: 6", "world.yaml: experiment.path_turns: must be in (0, 5] turns, got 6"},
      {"target_seconds: 60", "target_seconds: -1", "world.yaml: experiment.target_seconds: must be in (0, 60] s, got -1"},
      {"approach_scale: 1.0", "approach_scale: 0", "world.yaml: experiment.approach_scale: must be in (0, 1], got 0"},
      {"connect_timeout_s: 30", "connect_timeout_s: 0", "world.yaml: connect_timeout_s: must be in (0, 3600] s, got 0"},
      {"time_scale: 1.0", "time_scale: 2", "world.yaml: time.time_scale: must be in (0, 1]"},
      {"time:\n", "uinput: no\ntime:\n", "world.yaml: uinput: expected true or false, got 'no'"},
      {"time:\n", "uinput: [false]\ntime:\n", "world.yaml: uinput: expected true or false"},
  });
  expectSyntaxError("world.yaml", kParseWorld, "  path_turns: 5\n", "  path_turns: 5\n\tapproach: 1\n", 1);
}

TEST(ProgramConfig, EmptyAndMissingFilesAreNamed) {
  for (const auto& parse : {+[](const std::string& t) { (void)parseRobotConfig(t, "x.yaml", kHil); },
                            +[](const std::string& t) { (void)parseStationConfig(t, "x.yaml", kHil); },
                            +[](const std::string& t) { (void)parseWorldConfig(t, "x.yaml", kHil); }}) {
    try {
      parse("");
      ADD_FAILURE() << "an empty file was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("x.yaml: empty: model.urdf", 0), 0u) << e.what();
    }
    try {
      parse("- a list\n");
      ADD_FAILURE() << "a list was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), "x.yaml: expected a mapping, got a list");
    }
  }
  try {
    (void)loadRobotConfig(kHil + "/nothing.yaml");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), kHil + "/nothing.yaml: cannot open the configuration file");
  }
}

}  // namespace
}  // namespace teleloco::programs
