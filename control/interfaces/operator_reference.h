#pragma once
/// @file operator_reference.h
/// The robot's half of eqs. 1 and 4: the station sends the operator's motion as an offset since
/// an anchoring (hal/link.h); the robot composes it with an anchor it measured itself — its own
/// tip pose when it first saw the anchoring — so delay and loss can never make the reference
/// jump to a pose computed from a stale follower state.
///
/// Wind-up: a blocked tip (a bound, a singularity, contact) would let the offset run away from
/// the arm, which would snap back at its torque limit when released. The reference is held
/// within a configured distance of the measured tip, and the anchor moves by the excess, so the
/// motion the arm could not follow is dropped, not stored.

#include "control/hqp/stack.h"
#include "control/model/types.h"

namespace teleloco {

/// How the offset composes with the anchor.
enum class OffsetFrame : unsigned char {
  kAnchorTip,  ///< 3D mouse: x_ref = x_anchor · offset (eq. 1's increments in the tip frame)
  kRoot,       ///< leader arm: p_ref = p_anchor + Δp, R_ref = ΔR · R_anchor (eq. 4, root frame)
};

struct ReferenceBounds {
  double position = 0.05;  ///< max |p_ref − p| [m]
  double rotation = 0.3;   ///< max angle between R_ref and R [rad]
};

/// Empty if usable, else what is wrong (with the unit).
const char* validate(const ReferenceBounds& bounds);

class OperatorReference {
 public:
  explicit OperatorReference(const ReferenceBounds& bounds) : bounds_(bounds) {}

  /// A new anchoring at the follower's tip pose now: the reference is the tip, at rest.
  void anchor(const Pose& tip);

  /// This tick's reference: the offset (and its twist, in the offset's frame) composed with the
  /// anchor, held within the bounds of the measured tip. Allocation-free.
  const TipReference& update(OffsetFrame frame, const Pose& offset, const Vec6& twist, const Pose& tip);

  /// Keeps the reference where it is, at rest (holding: the operator's motion is not applied).
  void hold() { reference_.twist.setZero(); }

  const TipReference& reference() const { return reference_; }
  /// True if the last update() had to bound the reference (telemetry).
  bool bounded() const { return bounded_; }

 private:
  ReferenceBounds bounds_;
  Pose anchor_;
  TipReference reference_{};
  bool bounded_ = false;
};

}  // namespace teleloco
