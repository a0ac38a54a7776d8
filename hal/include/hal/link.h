#pragma once
/// @file link.h
/// The leader–follower link between the operator's station and the robot (docs/protocols.md §4):
/// one stream each way at 1 kHz. The station sends what the operator commands — modes, the
/// operator's motion since the present anchoring (an epoch), the base twist; the robot answers
/// with what it did — its tip pose, the modes and epoch in effect, its faults. The robot composes
/// the operator's motion with its own measured anchor, so delay or loss can never make the
/// reference jump to a pose computed from a stale follower state.
///
/// These are the payloads; a transport adds its own framing (ids, echoes and send times for the
/// round trip, checksums) and reports the link's quality.

#include <array>
#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

/// Each side's view of the link (docs/protocols.md §4.4), judged on its own clock.
enum class LinkState : std::uint8_t {
  kLive = 0,             ///< fresh messages within T1
  kHolding = 1,          ///< none for more than T1: base ramps to zero, arm holds
  kLost = 2,             ///< none for more than T2: the safe state
  kAwaitingEngage = 3,   ///< fresh again after holding or lost: nothing moves until re-engaged
};
inline constexpr std::uint8_t kLinkStateCount = 4;

/// Which device the operator uses; it also says how `offset` composes with the anchor.
enum class LinkInterface : std::uint8_t {
  kMouse = 0,  ///< offset in the anchor's tip frame: x_ref = x_anchor · offset (eq. 1's increments)
  kArm = 1,    ///< offset in the arm root frame: p_ref = p_anchor + Δp, R_ref = ΔR · R_anchor (eq. 4)
};

enum LinkCommandFlags : std::uint8_t {
  kLinkFlagEngage = 1u << 0,  ///< the operator holds the re-engage key
};
inline constexpr std::uint8_t kLinkCommandFlagsKnown = kLinkFlagEngage;

/// Station → robot.
struct LinkCommand {
  std::uint8_t control_mode = 0;  ///< 0 locomotion, 1 manipulation
  std::uint8_t motion_mode = 0;   ///< 0 translation, 1 rotation
  LinkInterface interface = LinkInterface::kMouse;
  std::uint8_t flags = 0;         ///< LinkCommandFlags
  /// The anchoring this command refers to: the station starts a new one at every switch into
  /// manipulation and at every re-engage; the robot anchors at its own pose when it first sees it.
  std::uint32_t epoch = 0;
  /// The operator's motion since the epoch began, composed per `interface` [m].
  std::array<double, 3> offset_position{};
  std::array<double, 4> offset_quaternion{1, 0, 0, 0};  ///< (w, x, y, z), unit
  /// The reference's velocity (eq. 7's feed-forward ẋ_d), in the frame of `offset` (v, ω).
  std::array<double, 6> twist{};
  std::array<double, 3> base_twist{};  ///< desired base twist v_x, v_y [m/s], ω_z [rad/s]
  LinkState station_state = LinkState::kLive;  ///< the station's view of the link
};

/// Robot → station.
struct LinkStatus {
  std::array<double, 3> tip_position{};                ///< follower tip, arm root frame [m]
  std::array<double, 4> tip_quaternion{1, 0, 0, 0};    ///< its orientation (w, x, y, z)
  std::uint8_t control_mode = 0;                       ///< in effect on the robot
  std::uint8_t motion_mode = 0;
  std::uint32_t epoch = 0;                             ///< the last epoch the robot anchored
  std::uint32_t faults = 0;                            ///< the robot supervisor's fault bits
  std::uint8_t hqp_status = 0;
  LinkState robot_state = LinkState::kLive;            ///< the robot's view of the link
  std::array<double, 3> base_twist{};                  ///< measured (odometry) [m/s, rad/s]
};

/// What a transport measures about the stream it receives.
struct LinkQuality {
  double round_trip = 0.0;         ///< smoothed round trip from the echoes [s], 0 before the first
  float success_rate = 0.0f;       ///< fresh messages received in the last 100 periods
  std::uint64_t received = 0;      ///< accepted messages
  std::uint64_t dropped = 0;       ///< malformed, stale or duplicate messages
};

/// One end of the link. Template parameters: what it sends and what it receives.
template <class Out, class In>
class LinkEnd : public Device {
 public:
  using Sent = Out;
  using Received = In;
  virtual Status send(const Out& message) = 0;
  /// The newest message not received before; kError (message untouched) if none is new.
  virtual Status receive(In& message) = 0;
  virtual LinkQuality quality() const = 0;
};

using StationLink = LinkEnd<LinkCommand, LinkStatus>;  ///< the station's end
using RobotLink = LinkEnd<LinkStatus, LinkCommand>;    ///< the robot's end

}  // namespace teleloco::hal
