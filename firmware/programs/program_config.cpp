#include "firmware/programs/program_config.h"

#include "hal/linux/can_transports.h"

#include <Eigen/LU>

#include <cmath>
#include <exception>
#include <numbers>
#include <set>

#include "control/config/yaml_reader.h"
#include "control/interfaces/mouse_mapping.h"
#include "control/model/kinematics.h"
#include "control/model/urdf_loader.h"
#include "firmware/teleop/overrun_watch.h"
#include "hal/linux/canopen.h"
#include "hal/linux/link_key.h"

namespace teleloco::programs {
namespace {

/// control.stale_timeout_ms of the robot and the station: its lower end is the controllers' own
/// (exec::kMinStaleTimeout), so a value the reader takes is one their constructors take.
const Range kStaleTimeoutRange = Range::closed(hal::toSeconds(exec::kMinStaleTimeout) * 1e3, 1000);

constexpr double kPi = std::numbers::pi;
const std::string kAnyAddress = "0.0.0.0";

/// The settings' own validate() behind the per-key checks: what it still finds is named at key.
template <class Check>
void backstop(const YamlReader& r, const std::string& key, Check&& check) {
  try {
    check();
  } catch (const std::exception& e) {
    r.fail(key, e.what());
  }
}

void backstop(const YamlReader& r, const std::string& key, const char* problem) {
  if (*problem != '\0') r.fail(key, problem);
}

/// A duration as messages print it, in ms.
std::string formatMs(hal::Nanoseconds t) { return formatNumber(static_cast<double>(t) / 1e6) + " ms"; }

bool overlaps(const std::string& a, const std::string& b) { return a == b || a == kAnyAddress || b == kAnyAddress; }

/// Two sockets of one program must not ask for the same (address, port).
void distinctPorts(const YamlReader& r, const std::string& key_a, const std::string& address_a, std::uint16_t port_a,
                   const std::string& key_b, const std::string& address_b, std::uint16_t port_b) {
  if (port_a != 0 && port_a == port_b && overlaps(address_a, address_b)) {
    r.fail(key_b, std::to_string(port_b) + " is " + key_a + " as well (" + address_a + " and " + address_b +
                      " overlap): two sockets cannot bind it");
  }
}

// --- the parts the programs share

std::string readUrdf(const YamlSection& model, Model& parsed) {
  model.require("urdf", "the arm's model");
  std::string urdf;
  model.path("urdf", urdf);
  try {
    parsed = loadUrdfModel(urdf);
  } catch (const std::exception& e) {
    model.fail("urdf", e.what());
  }
  return urdf;
}

void readTime(const YamlSection& root, TimeSettings& t) {
  const YamlSection time = root.section("time", {"time_scale"});
  time.number("time_scale", t.time_scale, Range::positive(1.0), "× real time");
}

/// The real-time set-up of a deployed controller (hal/linux/realtime_setup.h).
void readRealtime(const YamlSection& root, hal::RealtimeSettings& rt) {
  const YamlSection s = root.section("realtime", {"policy", "priority", "cpu", "stack_kib", "heap_mib"});
  s.choice("policy", rt.policy,
           {{"required", hal::RealtimePolicy::kRequired}, {"best-effort", hal::RealtimePolicy::kBestEffort}});
  s.integer("priority", rt.priority, 1, 99, "(SCHED_FIFO)");
  s.integer("cpu", rt.cpu, -1, 1023, "(-1: not pinned)");
  std::int64_t kib = static_cast<std::int64_t>(rt.stack_bytes >> 10), mib = static_cast<std::int64_t>(rt.heap_bytes >> 20);
  if (s.integer("stack_kib", kib, 16, 4096, "KiB")) rt.stack_bytes = static_cast<std::size_t>(kib) << 10;
  if (s.integer("heap_mib", mib, 0, 4096, "MiB")) rt.heap_bytes = static_cast<std::size_t>(mib) << 20;
}

void readLog(const YamlSection& root, std::string& log) {
  if (!root.string("log", log)) return;
  if (log.front() == '/') root.fail("log", "must be relative: it is written under --out");
}

void readDuration(const YamlSection& root, double& duration) {
  root.number("duration_s", duration, Range::closed(0.0, 1e7), "s");
}

void readCanInterface(const YamlSection& s, std::string& name) {
  s.require("can_interface", "the SocketCAN interface of the drives (e.g. can0), or udp:LOCAL_PORT:PEER:PEER_PORT");
  s.string("can_interface", name);
  if (name.rfind("udp:", 0) == 0) {  // CAN frames over UDP (docs/protocols.md §2.6)
    try {
      (void)can::parseTransportSpec(name);
    } catch (const std::invalid_argument& e) {
      s.fail("can_interface", e.what());
    }
    return;
  }
  const bool plain = name.find_first_of("/ \t:") == std::string::npos && name != "." && name != "..";
  if (name.size() > 15 || !plain) {
    s.fail("can_interface", "'" + name + "' is not a network interface name (at most 15 characters, no '/', ':' or spaces)");
  }
}

/// Node ids of the four drives: 1–127 and distinct.
template <std::size_t N>
void readNodes(const YamlSection& s, std::array<std::uint8_t, N>& nodes) {
  s.integers("nodes", nodes, 1, 127, "");
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (nodes[i] == nodes[j]) {
        s.reader().fail(YamlReader::item(s.key("nodes"), i), "node id " + std::to_string(nodes[i]) + " is " +
                                                             YamlReader::item(s.key("nodes"), j) + " as well");
      }
    }
  }
}

/// A client of the arm protocol (docs/protocols.md §1): the robot's follower arm, the station's
/// leader.
void readArmClient(const YamlSection& s, hal::UdpArmSettings& a) {
  s.ipv4("address", a.address);
  s.port("port", a.port, false);
  s.ipv4("local_address", a.local_address);
  s.port("local_udp_port", a.local_udp_port, true);
  s.port("announce_udp_port", a.announce_udp_port, true);
  s.port("arm_udp_port", a.arm_udp_port, true);
  s.milliseconds("connect_timeout_ms", a.connect_timeout, Range::closed(10, 60000));
  s.milliseconds("request_timeout_ms", a.request_timeout, Range::closed(10, 60000));
  s.milliseconds("first_state_timeout_ms", a.first_state_timeout, Range::closed(10, 60000));
  s.milliseconds("period_ms", a.period, Range::closed(0.1, 100));
  s.integer("lost_state_limit", a.lost_state_limit, 2, 1000, "periods");
  backstop(s.reader(), s.key(), [&] { hal::validate(a); });
}

const std::set<std::string> kArmClientKeys = {
    "address", "port", "local_address", "local_udp_port", "announce_udp_port", "arm_udp_port",
    "connect_timeout_ms", "request_timeout_ms", "first_state_timeout_ms", "period_ms", "lost_state_limit"};

/// One end of the station–robot link, its key and its loss policy (T1, T2).
void readLink(const YamlSection& root, hal::UdpLinkSettings& l, exec::LinkTimeouts& t) {
  const YamlSection s = root.section("link", {"local_address", "local_port", "peer_address", "peer_port", "key_file",
                                              "max_drain", "hold_ms", "lost_ms"});
  s.require("local_port", "the other end sends here");
  s.require("peer_address", "the other end's address");
  s.require("peer_port", "the other end's local_port");
  s.require("key_file", "the link's pre-shared key, the same at both ends (teleloco keygen writes one)");
  std::string key_file;
  s.path("key_file", key_file);
  try {
    l.key = hal::readLinkKey(key_file);
  } catch (const std::exception& e) {
    s.fail("key_file", e.what());
  }
  s.ipv4("local_address", l.local_address);
  s.port("local_port", l.local_port, false);
  s.ipv4("peer_address", l.peer_address);
  s.port("peer_port", l.peer_port, false);
  s.integer("max_drain", l.max_drain, 1, 4096, "datagrams");
  s.milliseconds("hold_ms", t.hold, Range::closed(2, 1000));
  s.milliseconds("lost_ms", t.lost, Range::closed(2, 10000));
  if (t.lost <= t.hold) {
    s.fail(s.has("lost_ms") ? "lost_ms" : "hold_ms",
           "T2 (lost_ms, " + formatMs(t.lost) + ") must be greater than T1 (hold_ms, " + formatMs(t.hold) + ")");
  }
  backstop(s.reader(), s.key(), [&] { hal::validate(l); });
  backstop(s.reader(), s.key(), exec::validate(t));
}

/// (x, y, yaw) of a base quantity: x and y in lin_unit, yaw in ang_unit.
void readPlanar(const YamlSection& parent, const std::string& name, Vec3& v, const Range& range,
                const std::string& lin_unit, const std::string& ang_unit) {
  const YamlSection s = parent.section(name, {"x", "y", "yaw"});
  s.number("x", v.x(), range, lin_unit);
  s.number("y", v.y(), range, lin_unit);
  s.number("yaw", v.z(), range, ang_unit);
}

/// The keys of hal::Key in order, by name; the codes are the kernel's (linux/input-event-codes.h).
void readKeyCodes(const YamlSection& parent, std::array<std::uint16_t, hal::kKeyCount>& codes) {
  static const std::array<const char*, hal::kKeyCount> kNames = {"locomotion", "manipulation", "motion_mode",
                                                                 "engage"};
  const YamlSection s = parent.section("codes", {kNames.begin(), kNames.end()});
  for (std::size_t k = 0; k < kNames.size(); ++k) s.integer(kNames[k], codes[k], 1, 0x2ff, "(a KEY_* code)");
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j) {
      if (codes[k] == codes[j]) {
        s.fail(kNames[k], "key code " + std::to_string(codes[k]) + " is " + s.key(kNames[j]) + " as well");
      }
    }
  }
}

/// How an evdev device is found (a path, or USB ids) and read.
void readEvdevInput(const YamlSection& s, hal::EvdevInputSettings& in, bool ids_default) {
  if (s.has("device") && (s.has("vendor") || s.has("product"))) {
    s.fail("device", "give either device or vendor and product, not both");
  }
  if (s.has("vendor") != s.has("product") && !ids_default) {
    s.fail(s.has("vendor") ? "product" : "vendor", "missing (vendor and product go together)");
  }
  if (!ids_default && !s.has("device") && !s.has("vendor")) {
    s.fail("device", "missing (the device's path, or its vendor and product ids)");
  }
  if (s.string("device", in.match.path)) {
    if (in.match.path.front() != '/') s.fail("device", "must be an absolute path such as /dev/input/event3");
    in.match.vendor = 0;
    in.match.product = 0;
  }
  s.integer("vendor", in.match.vendor, 0, 0xffff, "(USB vendor id)");
  s.integer("product", in.match.product, 0, 0xffff, "(USB product id)");
  s.boolean("grab", in.grab);
  s.milliseconds("reopen_period_ms", in.reopen_period, Range::closed(10, 60000));
  s.milliseconds("poll_period_ms", in.poll_period, Range::closed(1, 1000));
}

/// A server of the arm protocol in the world.
void readArmServer(const YamlSection& s, sim::ArmServerSettings& a) {
  s.require("port", "the robot's arm.port or the station's leader.port");
  s.ipv4("address", a.address);
  s.port("port", a.port, false);
  s.port("udp_port", a.udp_port, true);
  s.integer("lost_command_limit", a.lost_command_limit, 2, 1000, "cycles");
  s.vector("tau_max", a.tau_max, Range::positive(1000), "N·m");
  backstop(s.reader(), s.key(), [&] { sim::validate(a); });
}

}  // namespace

// --- robot

RobotConfig parseRobotConfig(const std::string& yaml, const std::string& source, const std::string& folder) {
  const YamlReader r(source, folder);
  const YamlSection root(r, r.parse(yaml), "",
                         {"model", "arm", "base", "link", "control", "realtime", "time", "log", "duration_s"});
  if (!root.present()) r.fail("", "empty: model.urdf, model.stack, arm, base and link are required");
  RobotConfig c;
  c.source = source;

  const YamlSection model = root.section("model", {"urdf", "stack"});
  Model parsed;
  c.urdf = readUrdf(model, parsed);
  model.require("stack", "the follower's HQP stack, e.g. config/follower_stack.yaml");
  model.path("stack", c.stack);
  try {
    c.control.stack = loadStackSettings(c.stack, parsed);
  } catch (const ConfigError& e) {
    model.fail("stack", e.what());
  }

  c.arm.name = "follower arm";
  const YamlSection arm = root.section("arm", kArmClientKeys);
  arm.require("address", "the arm controller's IPv4 address");
  readArmClient(arm, c.arm);

  c.base.name = "base";
  const YamlSection base = root.section(
      "base", {"can_interface", "nodes", "controller_node", "mode", "cycle_ms", "bit_rate", "max_bus_load",
               "gear_ratio", "encoder_counts_per_rev", "wheel_acceleration", "quick_stop_deceleration",
               "quick_stop_option", "max_wheel_speed", "drive_heartbeat_ms", "controller_heartbeat_ms",
               "consumer_time_ms", "heartbeat_timeout_ms", "stale_timeout_ms", "boot_timeout_ms", "sdo_timeout_ms",
               "state_timeout_ms"});
  hal::Cia402BaseSettings& b = c.base;
  readCanInterface(base, c.can_interface);
  readNodes(base, b.nodes);
  base.integer("controller_node", b.controller_node, 1, 127, "");
  for (std::size_t i = 0; i < b.nodes.size(); ++i) {
    if (b.nodes[i] == b.controller_node) {
      base.fail("controller_node", "node id " + std::to_string(b.controller_node) + " is " +
                                       YamlReader::item(base.key("nodes"), i) + " as well");
    }
  }
  base.choice("mode", b.mode, {{"profile_velocity", canopen::kModeProfileVelocity},
                               {"cyclic_sync_velocity", canopen::kModeCyclicSynchronousVelocity}});
  base.milliseconds("cycle_ms", b.cycle, Range::closed(1, 100));
  base.number("bit_rate", b.bit_rate, Range::closed(10e3, 1e6), "bit/s");
  base.number("max_bus_load", b.max_bus_load, Range::closed(0.05, 0.9), "");
  base.number("gear_ratio", b.gear_ratio, Range::closed(0.01, 1000), "motor rev per wheel rev");
  base.number("encoder_counts_per_rev", b.encoder_counts_per_rev, Range::closed(1, 1e7), "counts");
  base.number("wheel_acceleration", b.wheel_acceleration, Range::closed(0.1, 1000), "rad/s²");
  base.number("quick_stop_deceleration", b.quick_stop_deceleration, Range::closed(0.1, 1000), "rad/s²");
  base.integer("quick_stop_option", b.quick_stop_option, 0, 8, "(0x605A)");
  base.number("max_wheel_speed", b.max_wheel_speed, Range::closed(0.1, 200), "rad/s");
  base.milliseconds("drive_heartbeat_ms", b.drive_heartbeat, Range::closed(1, 10000));
  base.milliseconds("controller_heartbeat_ms", b.controller_heartbeat, Range::closed(1, 10000));
  base.milliseconds("consumer_time_ms", b.consumer_time, Range::closed(1, 65535));
  base.milliseconds("heartbeat_timeout_ms", b.heartbeat_timeout, Range::closed(1, 60000));
  base.milliseconds("stale_timeout_ms", b.stale_timeout, Range::closed(1, 10000));
  base.milliseconds("boot_timeout_ms", b.boot_timeout, Range::closed(10, 60000));
  base.milliseconds("sdo_timeout_ms", b.sdo_timeout, Range::closed(1, 10000));
  base.milliseconds("state_timeout_ms", b.state_timeout, Range::closed(1, 10000));
  const auto ms = formatMs;
  if (b.consumer_time < 2 * b.controller_heartbeat) {
    base.fail("consumer_time_ms", "must be at least twice controller_heartbeat_ms (" + ms(b.controller_heartbeat) +
                                      "), got " + ms(b.consumer_time));
  }
  if (2 * b.heartbeat_timeout < 3 * b.drive_heartbeat) {
    base.fail("heartbeat_timeout_ms", "must be at least 1.5 × drive_heartbeat_ms (" + ms(b.drive_heartbeat) +
                                          "), got " + ms(b.heartbeat_timeout));
  }
  if (b.stale_timeout < 2 * b.cycle) {
    base.fail("stale_timeout_ms", "must be at least twice cycle_ms (" + ms(b.cycle) + "), got " + ms(b.stale_timeout));
  }
  if (b.max_wheel_speed * b.gear_ratio * b.encoder_counts_per_rev / (2 * kPi) > 2147483647.0) {
    base.fail("max_wheel_speed", "× gear_ratio × encoder_counts_per_rev overflows the drives' 32-bit velocity units");
  }
  if (const double load = hal::busLoad(b); load > b.max_bus_load) {
    base.fail("max_bus_load", "the worst-case bus load of this set-up is " + formatNumber(load) +
                                  ", above it (a longer cycle_ms or a higher bit_rate)");
  }
  backstop(r, "base", [&] { hal::validate(b); });

  c.link.name = "robot link";
  readLink(root, c.link, c.control.link);
  distinctPorts(r, "arm.local_udp_port", c.arm.local_address, c.arm.local_udp_port, "link.local_port",
                c.link.local_address, c.link.local_port);

  exec::RobotSettings& k = c.control;
  const YamlSection control = root.section("control", {"manipulability", "impedance", "reference_bounds", "geometry",
                                                        "base_limits", "base_start", "stale_timeout_ms",
                                                        "overrun_limit"});
  control.boolean("manipulability", k.manipulability);
  const YamlSection impedance =
      control.section("impedance", {"stiffness", "damping", "torque_rate_max", "max_joint_lag"});
  impedance.vector("stiffness", k.impedance.stiffness, Range::positive(10000), "N·m/rad");
  impedance.vector("damping", k.impedance.damping, Range::closed(0, 1000), "N·m·s/rad");
  impedance.number("torque_rate_max", k.impedance.torque_rate_max, Range::positive(100000), "N·m/s");
  impedance.vector("max_joint_lag", k.impedance.max_joint_lag, Range::positive(1.0), "rad");
  backstop(r, impedance.key(), validate(k.impedance));
  const YamlSection bounds = control.section("reference_bounds", {"position", "rotation"});
  bounds.number("position", k.reference_bounds.position, Range::positive(1.0), "m");
  bounds.number("rotation", k.reference_bounds.rotation, Range::positive(3.14), "rad");
  backstop(r, bounds.key(), validate(k.reference_bounds));
  const YamlSection geometry = control.section("geometry", {"wheel_radius", "half_length", "half_width"});
  geometry.number("wheel_radius", k.geometry.wheel_radius, Range::positive(1.0), "m");
  geometry.number("half_length", k.geometry.half_length, Range::positive(5.0), "m");
  geometry.number("half_width", k.geometry.half_width, Range::positive(5.0), "m");
  const YamlSection limits = control.section("base_limits", {"v_max", "a_max", "wheel_speed_max"});
  readPlanar(limits, "v_max", k.base_limits.v_max, Range::positive(10), "m/s", "rad/s");
  readPlanar(limits, "a_max", k.base_limits.a_max, Range::positive(100), "m/s²", "rad/s²");
  limits.number("wheel_speed_max", k.base_limits.wheel_speed_max, Range::positive(200), "rad/s");
  if (k.base_limits.wheel_speed_max > b.max_wheel_speed) {
    limits.fail("wheel_speed_max", "must not exceed base.max_wheel_speed (" + formatNumber(b.max_wheel_speed) +
                                       " rad/s, where the drives clamp), got " +
                                       formatNumber(k.base_limits.wheel_speed_max));
  }
  {
    const YamlSection start = control.section("base_start", {"x", "y", "yaw"});
    start.number("x", k.base_start.x(), Range::closed(-1000, 1000), "m");
    start.number("y", k.base_start.y(), Range::closed(-1000, 1000), "m");
    start.number("yaw", k.base_start.z(), Range::closed(-kPi, kPi), "rad");
  }
  control.milliseconds("stale_timeout_ms", k.stale_timeout, kStaleTimeoutRange);
  control.integer("overrun_limit", k.overrun_limit, 0, exec::OverrunWatch::kMaxLimit, "ticks");

  readRealtime(root, c.realtime);
  readTime(root, c.time);
  readLog(root, c.log);
  readDuration(root, c.duration);
  return c;
}

RobotConfig loadRobotConfig(const std::string& path) {
  return parseRobotConfig(YamlReader::readFile(path), path, YamlReader::folderOf(path));
}

// --- station

StationConfig parseStationConfig(const std::string& yaml, const std::string& source, const std::string& folder) {
  const YamlReader r(source, folder);
  const YamlSection root(r, r.parse(yaml), "",
                         {"model", "interface", "leader", "mouse", "keys", "link", "control", "realtime", "time",
                          "log", "status_line", "duration_s"});
  if (!root.present()) r.fail("", "empty: model.urdf, interface, keys and link are required");
  StationConfig c;
  c.source = source;
  exec::StationSettings& k = c.control;

  const YamlSection model = root.section("model", {"urdf"});
  Model parsed;
  c.urdf = readUrdf(model, parsed);

  root.require("interface", "arm or mouse: the operator's device");
  root.choice("interface", k.interface, {{"arm", exec::OperatorInterface::kArm}, {"mouse", exec::OperatorInterface::kMouse}});
  const bool arm = k.interface == exec::OperatorInterface::kArm;

  c.leader.name = "leader arm";
  const YamlSection leader = root.section("leader", kArmClientKeys);
  if (arm) leader.require("address", "the leader arm controller's IPv4 address, with interface arm");
  readArmClient(leader, c.leader);

  const YamlSection mouse = root.section("mouse", {"device", "vendor", "product", "grab", "reopen_period_ms",
                                                    "poll_period_ms", "silence_timeout_ms", "nominal_counts"});
  readEvdevInput(mouse, c.mouse.input, true);
  mouse.milliseconds("silence_timeout_ms", c.mouse.silence_timeout, Range::closed(1, 10000));
  mouse.number("nominal_counts", c.mouse.nominal_counts, Range::positive(32767), "counts");

  // `keys: none`: a station without a keyboard (a machine without input devices, e.g. a CI host).
  if (root.has("keys") && root.node("keys").IsScalar()) {
    const std::string none = r.string(root.node("keys"), root.key("keys"));
    if (none != "none") {
      root.fail("keys", "expected the mode keys' device (a mapping: device, or vendor and product) or none, got '" +
                            none + "'");
    }
    c.keyboard = false;
  } else {
    const YamlSection keys =
        root.section("keys", {"device", "vendor", "product", "grab", "reopen_period_ms", "poll_period_ms", "codes"});
    if (!keys.present()) {
      root.fail("keys", "missing (the mode keys' device: its path, or its vendor and product ids; or none)");
    }
    readEvdevInput(keys, c.keys.input, false);
    readKeyCodes(keys, c.keys.keys.codes);
  }

  c.link.name = "station link";
  readLink(root, c.link, k.link);
  distinctPorts(r, "leader.local_udp_port", c.leader.local_address, c.leader.local_udp_port, "link.local_port",
                c.link.local_address, c.link.local_port);

  const YamlSection control =
      root.section("control", {"initial_mode", "mouse_axes", "mouse_mapping", "leader_impedance",
                               "leader_torque_rate_max", "handle_planner", "pivot", "alignment", "scale",
                               "stale_timeout_ms", "overrun_limit"});
  control.choice("initial_mode", k.initial_mode,
                 {{"locomotion", ControlMode::kLocomotion}, {"manipulation", ControlMode::kManipulation}});
  const YamlSection axes = control.section("mouse_axes", {"full_scale", "dead_band", "window"});
  axes.number("full_scale", k.mouse_axes.full_scale, Range::positive(32767), "counts");
  axes.vector("dead_band", k.mouse_axes.dead_band, Range{0.0, 100.0, false, true}, "% of full scale");
  axes.integer("window", k.mouse_axes.window, 1, kMaxAverageWindow, "samples");
  backstop(r, axes.key(), validate(k.mouse_axes));

  const YamlSection mapping = control.section("mouse_mapping", {"base_max", "step_translation", "step_rotation"});
  readPlanar(mapping, "base_max", k.mouse_mapping.base_max, Range::positive(10), "m/s", "rad/s");
  mapping.number("step_translation", k.mouse_mapping.step_translation, Range{0.0, 0.1, true, true}, "m");
  mapping.number("step_rotation", k.mouse_mapping.step_rotation, Range{0.0, 0.5, true, true}, "rad");
  backstop(r, mapping.key(), validate(k.mouse_mapping));

  LeaderImpedanceSettings& li = k.leader_impedance;
  const YamlSection impedance =
      control.section("leader_impedance", {"stiffness", "damping", "nullspace_stiffness", "nullspace_damping",
                                           "nullspace_posture", "ramp_time_ms"});
  impedance.vector("stiffness", li.stiffness, Range::positive(10000), "N/m (x, y, z), N·m/rad (rx, ry, rz)");
  impedance.vector("damping", li.damping, Range::closed(0, 1000), "N·s/m (x, y, z), N·m·s/rad (rx, ry, rz)");
  impedance.vector("nullspace_stiffness", li.nullspace_stiffness, Range::closed(0, 1000), "N·m/rad");
  impedance.vector("nullspace_damping", li.nullspace_damping, Range::closed(0, 100), "N·m·s/rad");
  if (arm) impedance.require("nullspace_posture", "the leader's ergonomic posture, with interface arm");
  if (impedance.vector("nullspace_posture", li.nullspace_posture, Range::closed(-2 * kPi, 2 * kPi), "rad")) {
    for (int j = 0; j < kDof; ++j) {
      const double q = li.nullspace_posture(j);
      if (q < parsed.q_min(j) || q > parsed.q_max(j)) {
        r.fail(YamlReader::item(impedance.key("nullspace_posture"), static_cast<std::size_t>(j)),
               "must be within the joint's limits [" + formatNumber(parsed.q_min(j)) + ", " +
                   formatNumber(parsed.q_max(j)) + "] rad (model.urdf), got " + formatNumber(q));
      }
    }
  }
  impedance.millisecondsAsSeconds("ramp_time_ms", li.ramp_time, Range::closed(1, 10000));
  control.number("leader_torque_rate_max", k.leader_torque_rate_max, Range::positive(100000), "N·m/s");

  const YamlSection planner = control.section("handle_planner", {"dead_zone", "full_scale", "maximum"});
  planner.vector("dead_zone", k.handle_planner.dead_zone, Range::closed(0, 0.5), "m");
  planner.vector("full_scale", k.handle_planner.full_scale, Range::positive(1.0), "m");
  readPlanar(planner, "maximum", k.handle_planner.maximum, Range::positive(10), "m/s", "rad/s");
  for (int i = 0; i < 3; ++i) {
    if (k.handle_planner.full_scale(i) <= k.handle_planner.dead_zone(i)) {
      r.fail(YamlReader::item(planner.key("full_scale"), static_cast<std::size_t>(i)),
             "must be greater than dead_zone[" + std::to_string(i) + "] (" +
                 formatNumber(k.handle_planner.dead_zone(i)) + " m), got " +
                 formatNumber(k.handle_planner.full_scale(i)));
    }
  }

  // The pivot: given, or the leader's tip at its ergonomic (nullspace) posture, as teleloco sim
  // places it.
  const YamlSection pivot = control.section("pivot", {"position", "rotation"});
  if (pivot.present()) {
    pivot.require("position", "the pivot's origin in the leader's root frame");
    Vec3 position = Vec3::Zero();
    Vec3 angles = Vec3::Zero();
    pivot.vector("position", position, Range::closed(-2, 2), "m");
    pivot.vector("rotation", angles, Range::closed(-kPi, kPi), "rad");
    k.pivot.pose.p = position;
    k.pivot.pose.R = rotationXYZ(angles);
  } else {
    Data data;
    forwardKinematics(parsed, data, li.nullspace_posture);
    k.pivot.pose = data.oMtip;
  }

  if (control.has("alignment")) {
    const YAML::Node rows = control.node("alignment");
    const std::string key = control.key("alignment");
    if (!rows.IsSequence() || rows.size() != 3) r.fail(key, "expected 3 rows of 3 numbers (a rotation matrix)");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<double> row = r.numbers(rows[i], YamlReader::item(key, i), 3, Range::closed(-1, 1), "");
      for (std::size_t j = 0; j < 3; ++j) {
        k.alignment(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = row[j];
      }
    }
    const double error = (k.alignment.transpose() * k.alignment - Mat3::Identity()).norm();
    if (!(error < 1e-6)) {
      r.fail(key, "must be a rotation: its rows are not orthonormal (‖AᵀA − I‖ = " + formatNumber(error) + ")");
    }
    if (!(k.alignment.determinant() > 0.0)) r.fail(key, "must be a rotation: its determinant is −1 (a reflection)");
  }
  control.number("scale", k.scale, Range::positive(10), "(follower motion per handle motion)");
  control.milliseconds("stale_timeout_ms", k.stale_timeout, kStaleTimeoutRange);
  control.integer("overrun_limit", k.overrun_limit, 0, exec::OverrunWatch::kMaxLimit, "ticks");

  readRealtime(root, c.realtime);
  readTime(root, c.time);
  readLog(root, c.log);
  root.boolean("status_line", c.status_line);
  readDuration(root, c.duration);
  return c;
}

StationConfig loadStationConfig(const std::string& path) {
  return parseStationConfig(YamlReader::readFile(path), path, YamlReader::folderOf(path));
}

// --- world

WorldConfig parseWorldConfig(const std::string& yaml, const std::string& source, const std::string& folder) {
  const YamlReader r(source, folder);
  const YamlSection root(r, r.parse(yaml), "",
                         {"model", "follower_arm", "leader_arm", "drives", "mouse", "keys", "uinput", "time",
                          "experiment", "connect_timeout_s"});
  if (!root.present()) r.fail("", "empty: model.urdf, follower_arm, leader_arm and drives are required");
  WorldConfig c;
  c.source = source;

  const YamlSection model = root.section("model", {"urdf"});
  Model parsed;
  c.urdf = readUrdf(model, parsed);

  const std::set<std::string> server_keys = {"address", "port", "udp_port", "lost_command_limit", "tau_max"};
  readArmServer(root.section("follower_arm", server_keys), c.follower_arm);
  readArmServer(root.section("leader_arm", server_keys), c.leader_arm);
  distinctPorts(r, "follower_arm.port", c.follower_arm.address, c.follower_arm.port, "leader_arm.port",
                c.leader_arm.address, c.leader_arm.port);
  distinctPorts(r, "follower_arm.udp_port", c.follower_arm.address, c.follower_arm.udp_port, "leader_arm.udp_port",
                c.leader_arm.address, c.leader_arm.udp_port);

  const YamlSection drives =
      root.section("drives", {"can_interface", "nodes", "gear_ratio", "encoder_counts_per_rev", "boot_delay_ms",
                              "mode_switch_delay_ms", "velocity_window"});
  readCanInterface(drives, c.can_interface);
  readNodes(drives, c.drives.nodes);
  drives.number("gear_ratio", c.drives.gear_ratio, Range::closed(0.01, 1000), "motor rev per wheel rev");
  drives.number("encoder_counts_per_rev", c.drives.encoder_counts_per_rev, Range::closed(1, 1e7), "counts");
  drives.milliseconds("boot_delay_ms", c.drives.boot_delay, Range::closed(0, 10000));
  drives.milliseconds("mode_switch_delay_ms", c.drives.mode_switch_delay, Range::closed(0, 1000));
  drives.number("velocity_window", c.drives.velocity_window, Range::positive(10), "rad/s");

  const YamlSection mouse = root.section("mouse", {"name", "vendor", "product", "axes", "abs_range"});
  mouse.string("name", c.mouse.name);
  if (c.mouse.name.size() > 79) mouse.fail("name", "at most 79 characters (uinput's limit)");
  mouse.integer("vendor", c.mouse.vendor, 0, 0xffff, "(USB vendor id)");
  mouse.integer("product", c.mouse.product, 0, 0xffff, "(USB product id)");
  mouse.choice("axes", c.mouse.axes, {{"relative", sim::AxisKind::kRelative}, {"absolute", sim::AxisKind::kAbsolute}});
  mouse.integer("abs_range", c.mouse.abs_range, 1, 32767, "counts");

  const YamlSection keys = root.section("keys", {"name", "codes"});
  keys.string("name", c.keys.name);
  if (c.keys.name.size() > 79) keys.fail("name", "at most 79 characters (uinput's limit)");
  readKeyCodes(keys, c.keys.keys);
  root.boolean("uinput", c.uinput);

  readTime(root, c.time);
  const YamlSection experiment = root.section("experiment", {"path_turns", "target_seconds", "approach_scale"});
  experiment.number("path_turns", c.path_turns, Range::positive(5), "turns");
  experiment.number("target_seconds", c.target_seconds, Range::positive(60), "s");
  experiment.number("approach_scale", c.approach_scale, Range::positive(1), "");
  root.number("connect_timeout_s", c.connect_timeout, Range::positive(3600), "s");
  return c;
}

WorldConfig loadWorldConfig(const std::string& path) {
  return parseWorldConfig(YamlReader::readFile(path), path, YamlReader::folderOf(path));
}

}  // namespace teleloco::programs
