// The start-up configuration of `teleloco robot`, `station` and `world`: the shipped files load
// with the expected values, the templates document the structs' defaults, and the optional keys
// set their fields. (Bad inputs: test_program_config_errors.cpp.)
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "control/model/kinematics.h"
#include "firmware/programs/program_config.h"
#include "hal/linux/canopen.h"
#include "tests/firmware/program_config_files.h"
#include "tests/support/panda.h"

namespace teleloco::programs {
namespace {

// --- the shipped files

TEST(ProgramConfig, TheHilRobotFile) {
  const RobotConfig c = loadRobotConfig(kHil + "/robot.yaml");
  EXPECT_EQ(c.source, kHil + "/robot.yaml");
  // Relative paths resolve against the file's folder, not the working directory.
  EXPECT_EQ(canonical(c.urdf), canonical(kSource + "/models/panda/panda.urdf"));
  EXPECT_EQ(canonical(c.stack), canonical(kSource + "/config/follower_stack.yaml"));
  EXPECT_EQ(c.control.stack.level_count, StackSettings::paperDefaults().level_count);
  EXPECT_EQ(c.control.stack.qdd_max, StackSettings::paperDefaults().qdd_max);
  EXPECT_EQ(c.arm.name, "follower arm");
  EXPECT_EQ(c.arm.address, "127.0.0.1");
  EXPECT_EQ(c.arm.port, 47100);
  EXPECT_EQ(c.arm.local_address, "127.0.0.1");
  EXPECT_EQ(c.arm.local_udp_port, 47120);
  EXPECT_EQ(c.can_interface, "vcan0");
  EXPECT_EQ(c.base.nodes, (std::array<std::uint8_t, 4>{1, 2, 3, 4}));
  EXPECT_EQ(c.base.controller_node, 127);
  EXPECT_EQ(c.base.mode, canopen::kModeProfileVelocity);
  EXPECT_EQ(c.base.cycle, 5 * kMs);
  EXPECT_EQ(c.link.name, "robot link");
  EXPECT_EQ(c.link.local_address, "127.0.0.1");
  EXPECT_EQ(c.link.local_port, 47210);
  EXPECT_EQ(c.link.peer_address, "127.0.0.1");
  EXPECT_EQ(c.link.peer_port, 47220);
  EXPECT_EQ(c.control.link.hold, 20 * kMs);
  EXPECT_EQ(c.control.link.lost, 200 * kMs);
  EXPECT_EQ(c.realtime.policy, hal::RealtimePolicy::kBestEffort);  // a development machine
  EXPECT_EQ(c.realtime.cpu, -1);
  EXPECT_EQ(c.time.time_scale, 1.0);
  EXPECT_EQ(c.log, "robot.csv");
  EXPECT_EQ(c.duration, 0.0);
}

TEST(ProgramConfig, TheHilStationFile) {
  const StationConfig c = loadStationConfig(kHil + "/station.yaml");
  EXPECT_EQ(canonical(c.urdf), canonical(kSource + "/models/panda/panda.urdf"));
  EXPECT_EQ(c.control.interface, exec::OperatorInterface::kArm);
  EXPECT_EQ(c.leader.name, "leader arm");
  EXPECT_EQ(c.leader.address, "127.0.0.1");
  EXPECT_EQ(c.leader.port, 47101);
  EXPECT_EQ(c.leader.local_udp_port, 47121);
  EXPECT_EQ(c.mouse.input.match.path, "");
  EXPECT_EQ(c.mouse.input.match.vendor, 0x256f);
  EXPECT_EQ(c.mouse.input.match.product, 0xc635);
  EXPECT_EQ(c.keys.input.match.path, "");
  EXPECT_EQ(c.keys.input.match.vendor, 0);
  EXPECT_EQ(c.keys.input.match.product, 0);
  EXPECT_EQ(c.keys.keys.codes, (std::array<std::uint16_t, hal::kKeyCount>{38, 50, 57, 18}));
  EXPECT_EQ(c.link.name, "station link");
  EXPECT_EQ(c.link.local_port, 47220);
  EXPECT_EQ(c.link.peer_port, 47210);
  EXPECT_EQ(c.control.link.hold, 20 * kMs);
  EXPECT_EQ(c.control.link.lost, 200 * kMs);
  // The pivot is the leader's tip at its ergonomic posture (as teleloco sim places it).
  VecN q;
  q << 0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785;
  EXPECT_EQ(c.control.leader_impedance.nullspace_posture, q);
  Data data;
  forwardKinematics(test::pandaModel(), data, q);
  EXPECT_TRUE(c.control.pivot.pose.p.isApprox(data.oMtip.p, 1e-12));
  EXPECT_TRUE(c.control.pivot.pose.R.isApprox(data.oMtip.R, 1e-12));
  EXPECT_EQ(c.time.time_scale, 1.0);
  EXPECT_EQ(c.log, "station.csv");
  EXPECT_FALSE(c.status_line);
  EXPECT_EQ(c.duration, 0.0);
  EXPECT_TRUE(c.keyboard);
  EXPECT_EQ(c.control.initial_mode, ControlMode::kLocomotion);
}

TEST(ProgramConfig, TheHilWorldFile) {
  const WorldConfig c = loadWorldConfig(kHil + "/world.yaml");
  EXPECT_EQ(canonical(c.urdf), canonical(kSource + "/models/panda/panda.urdf"));
  EXPECT_EQ(c.follower_arm.address, "127.0.0.1");
  EXPECT_EQ(c.follower_arm.port, 47100);
  EXPECT_EQ(c.follower_arm.udp_port, 47110);
  EXPECT_EQ(c.leader_arm.address, "127.0.0.1");
  EXPECT_EQ(c.leader_arm.port, 47101);
  EXPECT_EQ(c.leader_arm.udp_port, 47111);
  EXPECT_EQ(c.can_interface, "vcan0");
  EXPECT_EQ(c.drives.nodes, (std::array<std::uint8_t, 4>{1, 2, 3, 4}));
  EXPECT_EQ(c.drives.gear_ratio, 20.0);
  EXPECT_EQ(c.drives.encoder_counts_per_rev, 4096.0);
  EXPECT_EQ(c.mouse.vendor, 0x256f);
  EXPECT_EQ(c.mouse.product, 0xc635);
  EXPECT_EQ(c.mouse.axes, sim::AxisKind::kRelative);
  EXPECT_EQ(c.keys.keys, (std::array<std::uint16_t, hal::kKeyCount>{38, 50, 57, 18}));
  EXPECT_EQ(c.time.time_scale, 1.0);
  EXPECT_EQ(c.path_turns, 5.0);
  EXPECT_EQ(c.target_seconds, 60.0);
  EXPECT_EQ(c.approach_scale, 1.0);
  EXPECT_EQ(c.connect_timeout, 30.0);
  EXPECT_TRUE(c.uinput);
}

TEST(ProgramConfig, TheHilFilesAgree) {
  const RobotConfig robot = loadRobotConfig(kHil + "/robot.yaml");
  const StationConfig station = loadStationConfig(kHil + "/station.yaml");
  const WorldConfig world = loadWorldConfig(kHil + "/world.yaml");
  EXPECT_EQ(robot.arm.port, world.follower_arm.port);
  EXPECT_EQ(station.leader.port, world.leader_arm.port);
  EXPECT_EQ(robot.link.peer_port, station.link.local_port);
  EXPECT_EQ(station.link.peer_port, robot.link.local_port);
  EXPECT_EQ(robot.can_interface, world.can_interface);
  EXPECT_EQ(robot.base.nodes, world.drives.nodes);
  EXPECT_EQ(robot.base.gear_ratio, world.drives.gear_ratio);
  EXPECT_EQ(robot.base.encoder_counts_per_rev, world.drives.encoder_counts_per_rev);
  EXPECT_EQ(station.mouse.input.match.vendor, world.mouse.vendor);
  EXPECT_EQ(station.mouse.input.match.product, world.mouse.product);
  EXPECT_EQ(station.keys.keys.codes, world.keys.keys);
  EXPECT_EQ(robot.time.time_scale, station.time.time_scale);
  EXPECT_EQ(robot.time.time_scale, world.time.time_scale);
  // Every UDP port bound on the one machine is distinct.
  const std::vector<std::uint16_t> udp = {robot.arm.local_udp_port, station.leader.local_udp_port,
                                          robot.link.local_port, station.link.local_port,
                                          world.follower_arm.udp_port, world.leader_arm.udp_port};
  for (std::size_t i = 0; i < udp.size(); ++i) {
    EXPECT_NE(udp[i], 0);
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(udp[i], udp[j]) << i << " " << j;
  }
}

// --- the templates: they load, and what they list as a default is the struct's default

void expectDefaults(const hal::UdpArmSettings& a) {
  const hal::UdpArmSettings d;
  EXPECT_EQ(a.port, d.port);
  EXPECT_EQ(a.local_address, d.local_address);
  EXPECT_EQ(a.local_udp_port, d.local_udp_port);
  EXPECT_EQ(a.announce_udp_port, d.announce_udp_port);
  EXPECT_EQ(a.arm_udp_port, d.arm_udp_port);
  EXPECT_EQ(a.connect_timeout, d.connect_timeout);
  EXPECT_EQ(a.request_timeout, d.request_timeout);
  EXPECT_EQ(a.first_state_timeout, d.first_state_timeout);
  EXPECT_EQ(a.period, d.period);
  EXPECT_EQ(a.lost_state_limit, d.lost_state_limit);
}

void expectDefaults(const hal::UdpLinkSettings& l, const exec::LinkTimeouts& t) {
  const hal::UdpLinkSettings d;
  EXPECT_EQ(l.local_address, d.local_address);
  EXPECT_EQ(l.max_drain, d.max_drain);
  const exec::LinkTimeouts dt;
  EXPECT_EQ(t.hold, dt.hold);
  EXPECT_EQ(t.lost, dt.lost);
}

void expectDefaults(const hal::RealtimeSettings& r) {
  const hal::RealtimeSettings d;
  EXPECT_EQ(r.policy, d.policy);
  EXPECT_EQ(r.priority, d.priority);
  EXPECT_EQ(r.cpu, d.cpu);
  EXPECT_EQ(r.stack_bytes, d.stack_bytes);
  EXPECT_EQ(r.heap_bytes, d.heap_bytes);
}

void expectDefaults(const hal::EvdevInputSettings& in) {
  const hal::EvdevInputSettings d;
  EXPECT_EQ(in.grab, d.grab);
  EXPECT_EQ(in.reopen_period, d.reopen_period);
  EXPECT_EQ(in.poll_period, d.poll_period);
}

TEST(ProgramConfig, TheRobotTemplateLoadsWithTheDefaults) {
  const RobotConfig c = parseRobotConfig(templateText("robot.yaml"), kTemplates + "/robot.yaml", kTemplates);
  const RobotConfig d;
  EXPECT_EQ(c.arm.address, "172.16.0.2");
  expectDefaults(c.arm);
  EXPECT_EQ(c.can_interface, "can0");
  const hal::Cia402BaseSettings& b = c.base;
  const hal::Cia402BaseSettings& db = d.base;
  EXPECT_EQ(b.nodes, db.nodes);
  EXPECT_EQ(b.controller_node, db.controller_node);
  EXPECT_EQ(b.mode, db.mode);
  EXPECT_EQ(b.cycle, db.cycle);
  EXPECT_EQ(b.bit_rate, db.bit_rate);
  EXPECT_EQ(b.max_bus_load, db.max_bus_load);
  EXPECT_EQ(b.gear_ratio, db.gear_ratio);
  EXPECT_EQ(b.encoder_counts_per_rev, db.encoder_counts_per_rev);
  EXPECT_EQ(b.wheel_acceleration, db.wheel_acceleration);
  EXPECT_EQ(b.quick_stop_deceleration, db.quick_stop_deceleration);
  EXPECT_EQ(b.quick_stop_option, db.quick_stop_option);
  EXPECT_EQ(b.max_wheel_speed, db.max_wheel_speed);
  EXPECT_EQ(b.drive_heartbeat, db.drive_heartbeat);
  EXPECT_EQ(b.controller_heartbeat, db.controller_heartbeat);
  EXPECT_EQ(b.consumer_time, db.consumer_time);
  EXPECT_EQ(b.heartbeat_timeout, db.heartbeat_timeout);
  EXPECT_EQ(b.stale_timeout, db.stale_timeout);
  EXPECT_EQ(b.boot_timeout, db.boot_timeout);
  EXPECT_EQ(b.sdo_timeout, db.sdo_timeout);
  EXPECT_EQ(b.state_timeout, db.state_timeout);
  EXPECT_EQ(c.link.peer_address, "192.168.10.1");
  expectDefaults(c.link, c.control.link);
  const exec::RobotSettings& k = c.control;
  const exec::RobotSettings& dk = d.control;
  EXPECT_EQ(k.manipulability, dk.manipulability);
  EXPECT_EQ(k.impedance.stiffness, dk.impedance.stiffness);
  EXPECT_EQ(k.impedance.damping, dk.impedance.damping);
  EXPECT_EQ(k.impedance.torque_rate_max, dk.impedance.torque_rate_max);
  EXPECT_EQ(k.impedance.max_joint_lag, dk.impedance.max_joint_lag);
  EXPECT_EQ(k.reference_bounds.position, dk.reference_bounds.position);
  EXPECT_EQ(k.reference_bounds.rotation, dk.reference_bounds.rotation);
  EXPECT_EQ(k.geometry.wheel_radius, dk.geometry.wheel_radius);
  EXPECT_EQ(k.geometry.half_length, dk.geometry.half_length);
  EXPECT_EQ(k.geometry.half_width, dk.geometry.half_width);
  EXPECT_EQ(k.base_limits.v_max, dk.base_limits.v_max);
  EXPECT_EQ(k.base_limits.a_max, dk.base_limits.a_max);
  EXPECT_EQ(k.base_limits.wheel_speed_max, dk.base_limits.wheel_speed_max);
  EXPECT_EQ(k.base_start, dk.base_start);
  EXPECT_EQ(k.stale_timeout, dk.stale_timeout);
  EXPECT_EQ(k.overrun_limit, dk.overrun_limit);
  expectDefaults(c.realtime);
  EXPECT_EQ(c.time.time_scale, d.time.time_scale);
  EXPECT_EQ(c.log, d.log);
  EXPECT_EQ(c.duration, d.duration);
}

TEST(ProgramConfig, TheStationTemplateLoadsWithTheDefaults) {
  const StationConfig c = parseStationConfig(templateText("station.yaml"), kTemplates + "/station.yaml", kTemplates);
  const StationConfig d;
  EXPECT_EQ(c.control.interface, exec::OperatorInterface::kArm);
  EXPECT_EQ(c.leader.address, "172.16.1.2");
  expectDefaults(c.leader);
  expectDefaults(c.mouse.input);
  EXPECT_EQ(c.mouse.input.match.vendor, d.mouse.input.match.vendor);
  EXPECT_EQ(c.mouse.input.match.product, d.mouse.input.match.product);
  EXPECT_EQ(c.mouse.silence_timeout, d.mouse.silence_timeout);
  EXPECT_EQ(c.mouse.nominal_counts, d.mouse.nominal_counts);
  expectDefaults(c.keys.input);
  EXPECT_EQ(c.keys.input.match.path, "/dev/input/by-id/usb-Your_Keyboard-event-kbd");
  EXPECT_EQ(c.keys.keys.codes, d.keys.keys.codes);
  EXPECT_EQ(c.link.peer_address, "192.168.10.2");
  expectDefaults(c.link, c.control.link);
  const exec::StationSettings& k = c.control;
  const exec::StationSettings& dk = d.control;
  EXPECT_EQ(k.mouse_axes.full_scale, dk.mouse_axes.full_scale);
  EXPECT_EQ(k.mouse_axes.dead_band, dk.mouse_axes.dead_band);
  EXPECT_EQ(k.mouse_axes.window, dk.mouse_axes.window);
  EXPECT_EQ(k.mouse_mapping.base_max, dk.mouse_mapping.base_max);
  EXPECT_EQ(k.mouse_mapping.step_translation, dk.mouse_mapping.step_translation);
  EXPECT_EQ(k.mouse_mapping.step_rotation, dk.mouse_mapping.step_rotation);
  EXPECT_EQ(k.leader_impedance.stiffness, dk.leader_impedance.stiffness);
  EXPECT_EQ(k.leader_impedance.damping, dk.leader_impedance.damping);
  EXPECT_EQ(k.leader_impedance.nullspace_stiffness, dk.leader_impedance.nullspace_stiffness);
  EXPECT_EQ(k.leader_impedance.nullspace_damping, dk.leader_impedance.nullspace_damping);
  EXPECT_EQ(k.leader_impedance.ramp_time, dk.leader_impedance.ramp_time);
  EXPECT_EQ(k.leader_torque_rate_max, dk.leader_torque_rate_max);
  EXPECT_EQ(k.handle_planner.dead_zone, dk.handle_planner.dead_zone);
  EXPECT_EQ(k.handle_planner.full_scale, dk.handle_planner.full_scale);
  EXPECT_EQ(k.handle_planner.maximum, dk.handle_planner.maximum);
  EXPECT_EQ(k.alignment, dk.alignment);
  EXPECT_EQ(k.scale, dk.scale);
  EXPECT_EQ(k.stale_timeout, dk.stale_timeout);
  expectDefaults(c.realtime);
  EXPECT_EQ(c.time.time_scale, d.time.time_scale);
  EXPECT_EQ(c.log, d.log);
  EXPECT_EQ(c.status_line, d.status_line);
  EXPECT_EQ(c.duration, d.duration);
  EXPECT_EQ(c.keyboard, d.keyboard);
  EXPECT_EQ(k.initial_mode, dk.initial_mode);
}

TEST(ProgramConfig, TheWorldTemplateLoadsWithTheDefaults) {
  const WorldConfig c = loadWorldConfig(kTemplates + "/world.yaml");
  const WorldConfig d;
  for (const sim::ArmServerSettings* a : {&c.follower_arm, &c.leader_arm}) {
    const sim::ArmServerSettings ds;
    EXPECT_EQ(a->address, ds.address);
    EXPECT_EQ(a->udp_port, ds.udp_port);
    EXPECT_EQ(a->lost_command_limit, ds.lost_command_limit);
    EXPECT_EQ(a->tau_max, ds.tau_max);
  }
  EXPECT_EQ(c.follower_arm.port, 47100);
  EXPECT_EQ(c.leader_arm.port, 47101);
  EXPECT_EQ(c.can_interface, d.can_interface);
  EXPECT_EQ(c.drives.nodes, d.drives.nodes);
  EXPECT_EQ(c.drives.gear_ratio, d.drives.gear_ratio);
  EXPECT_EQ(c.drives.encoder_counts_per_rev, d.drives.encoder_counts_per_rev);
  EXPECT_EQ(c.drives.boot_delay, d.drives.boot_delay);
  EXPECT_EQ(c.drives.mode_switch_delay, d.drives.mode_switch_delay);
  EXPECT_EQ(c.drives.velocity_window, d.drives.velocity_window);
  EXPECT_EQ(c.mouse.name, d.mouse.name);
  EXPECT_EQ(c.mouse.vendor, d.mouse.vendor);
  EXPECT_EQ(c.mouse.product, d.mouse.product);
  EXPECT_EQ(c.mouse.axes, d.mouse.axes);
  EXPECT_EQ(c.mouse.abs_range, d.mouse.abs_range);
  EXPECT_EQ(c.keys.name, d.keys.name);
  EXPECT_EQ(c.keys.keys, d.keys.keys);
  EXPECT_EQ(c.time.time_scale, d.time.time_scale);
  EXPECT_EQ(c.path_turns, d.path_turns);
  EXPECT_EQ(c.target_seconds, d.target_seconds);
  EXPECT_EQ(c.approach_scale, d.approach_scale);
  EXPECT_EQ(c.connect_timeout, d.connect_timeout);
  EXPECT_EQ(c.uinput, d.uinput);
}

// --- what each key holds

TEST(ProgramConfig, OptionalKeysSetTheirFields) {
  const std::string extra =
      "control:\n"
      "  manipulability: false\n"
      "  impedance: {stiffness: [1, 2, 3, 4, 5, 6, 7], torque_rate_max: 500}\n"
      "  reference_bounds: {position: 0.1, rotation: 0.5}\n"
      "  base_limits: {v_max: {x: 0.5, y: 0.4, yaw: 0.3}, wheel_speed_max: 15}\n"
      "  base_start: {x: 1.5, y: -2, yaw: 0.5}\n"
      "  stale_timeout_ms: 30\n"
      "  overrun_limit: 0\n";
  std::string text = readText(kHil + "/robot.yaml");
  replaceOnce(text, "cycle_ms: 5", "cycle_ms: 2.5\n  heartbeat_timeout_ms: 0x96");
  replaceOnce(text, "mode: profile_velocity", "mode: cyclic_sync_velocity");
  replaceOnce(text, "policy: best-effort", "policy: required\n  priority: 95\n  stack_kib: 1024\n  heap_mib: 16");
  replaceOnce(text, "cpu: -1", "cpu: 1");
  const RobotConfig c = parseRobotConfig(text + extra, "robot.yaml", kHil);
  EXPECT_EQ(c.base.cycle, 2'500'000);
  EXPECT_EQ(c.base.mode, canopen::kModeCyclicSynchronousVelocity);
  EXPECT_EQ(c.base.heartbeat_timeout, 150 * kMs);
  EXPECT_FALSE(c.control.manipulability);
  EXPECT_EQ(c.control.impedance.stiffness, (VecN() << 1, 2, 3, 4, 5, 6, 7).finished());
  EXPECT_EQ(c.control.impedance.damping, JointImpedanceSettings{}.damping);  // absent: the default
  EXPECT_EQ(c.control.impedance.torque_rate_max, 500.0);
  EXPECT_EQ(c.control.reference_bounds.position, 0.1);
  EXPECT_EQ(c.control.reference_bounds.rotation, 0.5);
  EXPECT_EQ(c.control.base_limits.v_max, Vec3(0.5, 0.4, 0.3));
  EXPECT_EQ(c.control.base_limits.wheel_speed_max, 15.0);
  EXPECT_EQ(c.control.base_start, Vec3(1.5, -2.0, 0.5));
  EXPECT_EQ(c.control.stale_timeout, 30 * kMs);
  EXPECT_EQ(c.control.overrun_limit, 0);
  EXPECT_EQ(c.realtime.policy, hal::RealtimePolicy::kRequired);
  EXPECT_EQ(c.realtime.priority, 95);
  EXPECT_EQ(c.realtime.cpu, 1);
  EXPECT_EQ(c.realtime.stack_bytes, 1024u << 10);
  EXPECT_EQ(c.realtime.heap_bytes, 16u << 20);

  // The mouse interface needs neither the leader's address nor its posture; an explicit pivot.
  std::string station = readText(kHil + "/station.yaml");
  replaceOnce(station, "interface: arm", "interface: mouse");
  replaceOnce(station, "  address: 127.0.0.1\n  port: 47101\n", "");
  replaceOnce(station, "    nullspace_posture: [0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785]\n",
                  "    ramp_time_ms: 250\n"
                  "  pivot: {position: [0.3, 0.1, 0.5], rotation: [0, 0, 1.5707963267948966]}\n"
                  "  alignment: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]\n"
                  "  scale: 0.5\n");
  replaceOnce(station, "  vendor: 0x256f\n  product: 0xc635\n", "  device: /dev/input/event7\n  grab: true\n");
  const StationConfig s = parseStationConfig(station, "station.yaml", kHil);
  EXPECT_EQ(s.control.interface, exec::OperatorInterface::kMouse);
  EXPECT_EQ(s.mouse.input.match.path, "/dev/input/event7");
  EXPECT_TRUE(s.mouse.input.grab);
  EXPECT_EQ(s.control.leader_impedance.ramp_time, 0.25);
  EXPECT_EQ(s.control.pivot.pose.p, Vec3(0.3, 0.1, 0.5));
  EXPECT_TRUE(s.control.pivot.pose.R.isApprox((Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished(), 1e-12));
  EXPECT_EQ(s.control.alignment, (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished());
  EXPECT_EQ(s.control.scale, 0.5);
}

TEST(ProgramConfig, AHostWithoutInputDevices) {
  // The station: `keys: none` and a start in manipulation (tests/hil/host_netns_run.sh).
  std::string station = readText(kHil + "/station.yaml");
  const auto keys = station.find("keys:\n");
  const auto link = station.find("link:\n");
  ASSERT_NE(keys, std::string::npos);
  ASSERT_NE(link, std::string::npos);
  station.replace(keys, link - keys, "keys: none\n");
  replaceOnce(station, "control:\n", "control:\n  initial_mode: manipulation\n");
  const StationConfig s = parseStationConfig(station, "station.yaml", kHil);
  EXPECT_FALSE(s.keyboard);
  EXPECT_EQ(s.control.initial_mode, ControlMode::kManipulation);
  EXPECT_EQ(s.control.interface, exec::OperatorInterface::kArm);

  std::string locomotion = readText(kHil + "/station.yaml");
  replaceOnce(locomotion, "control:\n", "control:\n  initial_mode: locomotion\n");
  const StationConfig l = parseStationConfig(locomotion, "station.yaml", kHil);
  EXPECT_TRUE(l.keyboard);
  EXPECT_EQ(l.control.initial_mode, ControlMode::kLocomotion);

  // The world: `uinput: false`, and explicitly true.
  for (const bool uinput : {false, true}) {
    std::string world = readText(kHil + "/world.yaml");
    replaceOnce(world, "time:\n", std::string("uinput: ") + (uinput ? "true" : "false") + "\ntime:\n");
    EXPECT_EQ(parseWorldConfig(world, "world.yaml", kHil).uinput, uinput);
  }
}

}  // namespace
}  // namespace teleloco::programs
