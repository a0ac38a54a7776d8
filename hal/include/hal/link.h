#pragma once
/// @file link.h
/// The leader–follower link: the leader station sends the operator's command (modes, the
/// follower's end-effector reference, the base twist), the follower side receives it. A packed,
/// versioned POD with a sequence number, so a real transport can carry it byte for byte.

#include <array>
#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

inline constexpr std::uint16_t kLinkVersion = 1;

struct LinkMessage {
  std::uint16_t version = kLinkVersion;
  std::uint8_t control_mode = 0;           ///< 0 locomotion, 1 manipulation
  std::uint8_t motion_mode = 0;            ///< 0 translation, 1 rotation
  std::uint32_t sequence = 0;
  Nanoseconds stamp = 0;
  std::array<double, 3> position{};        ///< follower tip reference, arm root frame [m]
  std::array<double, 4> quaternion{1, 0, 0, 0};  ///< its orientation (w, x, y, z)
  std::array<double, 3> base_twist{};      ///< desired base twist v_x, v_y [m/s], ω_z [rad/s]
};
static_assert(sizeof(LinkMessage) == 96, "LinkMessage is a wire format");

class LeaderFollowerLink : public Device {
 public:
  virtual Status send(const LinkMessage& message) = 0;
  /// The newest message not yet received; kError (and message untouched) if there is none.
  virtual Status receive(LinkMessage& message) = 0;
};

}  // namespace teleloco::hal
