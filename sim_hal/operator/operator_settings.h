#pragma once
/// @file operator_settings.h
/// The one set of human parameters of the synthetic operator. The same values drive both
/// interfaces: the interfaces' differences must come from the interfaces themselves.

#include <cstdint>

#include "control/model/types.h"

namespace teleloco::sim {

struct OperatorSettings {
  std::uint64_t seed = 1;  ///< seeds every random draw of a run

  // --- perception and decision ---
  double reaction_delay = 0.2;          ///< visual-motor delay [s] (≤ 0.5)
  double replan_period = 0.15;          ///< intermittent control: a new sub-movement every [s]
  double perception_noise = 3e-3;       ///< σ of perceived positions [m] (per look; a remote view)
  double perception_noise_yaw = 0.005;  ///< σ of the perceived base heading [rad]
  /// Visual feedback on the plan-to-world mismatch seen (delay-matched against the operator's
  /// own plan, an efference copy). Position device: the fraction of it the next goal is aimed
  /// off by, per look [-]; rate device: the extra rate per metre (radian) of it [1/s].
  double correction_gain = 0.3;
  double rate_feedback_gain = 1.0;
  double correction_max = 0.5;  ///< bound on that correction, per axis [m or rad]

  // --- the hand's plan (task space: the follower's tip, or the base pose) ---
  double hand_speed = 0.35;                ///< tip speed limit [m/s]
  double hand_accel = 1.5;                 ///< tip acceleration limit [m/s²]
  double min_segment = 0.3;                ///< shortest sub-movement [s]
  Vec3 drive_speed = Vec3(0.4, 0.4, 0.4);  ///< base plan limits v_x, v_y [m/s], ω [rad/s]
  Vec3 drive_accel = Vec3(0.4, 0.4, 0.5);  ///< [m/s², rad/s²]
  double motion_noise_gain = 0.03;         ///< σ of a sub-movement's end point per metre moved [-]
  double motion_noise_floor = 1e-3;        ///< σ of a sub-movement's end point at rest [m]
  double tremor_frequency = 9.0;           ///< physiological tremor [Hz]
  double tremor_amplitude = 1e-4;          ///< of the hand, per axis [m]

  // --- the hand on the devices ---
  double key_hold = 0.12;            ///< a key or button press lasts [s]
  double switch_pause = 0.4;         ///< after a mode switch, before moving on [s]
  double hand_stiffness = 300.0;     ///< hand-handle coupling [N/m]
  double hand_damping = 30.0;        ///< [N·s/m]
  double hand_rot_stiffness = 10.0;  ///< [N·m/rad]
  double hand_rot_damping = 0.5;     ///< [N·m·s/rad]
  /// How much further than the wanted handle displacement a trained user moves the hand while
  /// the leader holds its pivot (the feel of the device: ≈ 1 + leader/hand stiffness).
  double handle_feel = 2.3;

  // --- path tracking ---
  double park_tolerance = 0.03;      ///< base parked within [m]
  double park_yaw_tolerance = 0.05;  ///< and [rad]
  double draw_speed = 0.75;          ///< angular pace along the circle at no error [rad/s]
  double draw_error_ref = 0.01;      ///< the pace halves at this perceived error [m]
  double draw_horizon = 0.3;         ///< look-ahead of each drawing sub-movement [s]
  double draw_turns = 5.0;           ///< turns to draw

  // --- target selection ---
  double trial_duration = 60.0;    ///< [s]
  double hover_height = 0.05;      ///< above the belt while moving [m]
  double dip_height = 0.003;       ///< aimed at when dipping, above the belt [m]
  double dip_lead = 0.08;          ///< lag expected of the follower behind the hand, added to
                                   ///< the dip's own time to the touch when timing it [s]
  double reach_half_width = 0.35;  ///< targets considered within ± this of the base along y [m]
  double aim_sigma = 0.03;         ///< the operator's own estimate of its aiming error [m]
  double target_noise = 0.01;      ///< σ of a chosen target's misjudged position on the belt [m]
  double timing_noise = 0.04;  ///< σ of the dip's timing (interception studies: 30–50 ms) [s]
  double choice_noise = 0.3;   ///< σ of the log-utility noise of a choice [-]
};

}  // namespace teleloco::sim
