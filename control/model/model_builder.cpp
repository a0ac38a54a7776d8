#include "control/model/model_builder.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace teleloco {
namespace {

[[noreturn]] void fail(const ChainDescription& chain, const std::string& what) {
  throw ModelError(chain.source + ": " + what);
}

std::string quoted(const std::string& name) { return "'" + name + "'"; }

/// Mass properties of two bodies given in one frame, combined (parallel-axis theorem).
BodyInertia combine(const BodyInertia& a, const BodyInertia& b) {
  BodyInertia sum;
  sum.mass = a.mass + b.mass;
  if (sum.mass <= 0.0) return sum;
  sum.com = (a.mass * a.com + b.mass * b.com) / sum.mass;
  auto shifted = [&sum](const BodyInertia& x) {
    const Vec3 d = x.com - sum.com;
    return Mat3(x.inertia + x.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  sum.inertia = shifted(a) + shifted(b);
  return sum;
}

/// A body given in a child frame, re-expressed in the parent frame.
BodyInertia transformed(const Pose& parent_from_child, const BodyInertia& x) {
  return {x.mass, parent_from_child.act(x.com),
          parent_from_child.R * x.inertia * parent_from_child.R.transpose()};
}

void checkInertia(const ChainDescription& chain, const std::string& link, const BodyInertia& b) {
  if (!std::isfinite(b.mass) || b.mass <= 0.0) {
    std::ostringstream m;
    m << "link " << quoted(link) << " has non-positive mass " << b.mass << " kg";
    fail(chain, m.str());
  }
  if (!b.com.allFinite() || !b.inertia.allFinite()) {
    fail(chain, "link " + quoted(link) + " has a non-finite centre of mass or inertia");
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(b.inertia, Eigen::EigenvaluesOnly);
  const Vec3 p = eig.eigenvalues();  // ascending
  if (p(0) <= 0.0) {
    std::ostringstream m;
    m << "link " << quoted(link) << " has an inertia that is not positive definite (principal "
      << "moments " << p(0) << ", " << p(1) << ", " << p(2) << " kg·m²)";
    fail(chain, m.str());
  }
  // A real body's principal moments satisfy the triangle inequality (I1 + I2 >= I3).
  if (p(0) + p(1) < p(2) * (1.0 - 1e-9)) {
    std::ostringstream m;
    m << "link " << quoted(link) << " has a physically impossible inertia: principal moments "
      << p(0) << " + " << p(1) << " < " << p(2) << " kg·m² (triangle inequality)";
    fail(chain, m.str());
  }
}

void checkLimits(const ChainDescription& chain, const SegmentDescription& s) {
  if (!s.limits) fail(chain, "joint " + quoted(s.joint_name) + " has no <limit>");
  const JointLimits& l = *s.limits;
  std::ostringstream m;
  m << "joint " << quoted(s.joint_name) << " has ";
  if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower >= l.upper) {
    m << "an empty position range [" << l.lower << ", " << l.upper << "] rad";
    fail(chain, m.str());
  }
  if (!std::isfinite(l.velocity) || l.velocity <= 0.0) {
    m << "a non-positive velocity limit " << l.velocity << " rad/s";
    fail(chain, m.str());
  }
  if (!std::isfinite(l.effort) || l.effort <= 0.0) {
    m << "a non-positive effort limit " << l.effort << " N·m";
    fail(chain, m.str());
  }
}

}  // namespace

Model buildModel(const ChainDescription& chain) {
  int moving = 0;
  for (const SegmentDescription& s : chain.segments) {
    if (s.type == SegmentDescription::Type::kOther) {
      fail(chain, "joint " + quoted(s.joint_name) + " is of type '" + s.type_name +
                      "'; only revolute and fixed joints are supported on the chain");
    }
    if (s.type == SegmentDescription::Type::kRevolute) ++moving;
  }
  if (moving != kDof) {
    fail(chain, "the chain from " + quoted(chain.root_link) + " to " + quoted(chain.tip_link) +
                    " has " + std::to_string(moving) + " moving joints; teleloco needs exactly " +
                    std::to_string(kDof));
  }
  if (!chain.gravity.allFinite()) fail(chain, "gravity is not finite");

  Model model;
  model.source = chain.source;
  model.root_link = chain.root_link;
  model.tip_link = chain.tip_link;
  model.gravity = chain.gravity;

  Pose pending;  // fixed transforms met since the last moving body (or the root)
  int body = -1;
  for (const SegmentDescription& s : chain.segments) {
    if (!s.origin.R.allFinite() || !s.origin.p.allFinite()) {
      fail(chain, "joint " + quoted(s.joint_name) + " has a non-finite origin");
    }
    if (s.type == SegmentDescription::Type::kRevolute) {
      ++body;
      checkLimits(chain, s);
      const double axis_norm = s.axis.norm();
      if (!std::isfinite(axis_norm) || axis_norm < 1e-9) {
        fail(chain, "joint " + quoted(s.joint_name) + " has a zero or non-finite axis");
      }
      if (!s.inertia) {
        fail(chain, "link " + quoted(s.link_name) + " (moved by joint " + quoted(s.joint_name) +
                        ") has no <inertial>");
      }
      checkInertia(chain, s.link_name, *s.inertia);
      const auto i = static_cast<std::size_t>(body);
      model.parent_to_joint[i] = pending * s.origin;
      model.axis[i] = s.axis / axis_norm;
      model.body[i] = *s.inertia;
      model.q_min(body) = s.limits->lower;
      model.q_max(body) = s.limits->upper;
      model.qd_max(body) = s.limits->velocity;
      model.tau_max(body) = s.limits->effort;
      model.damping(body) = s.damping;
      model.joint_names[i] = s.joint_name;
      model.link_names[i] = s.link_name;
      pending = Pose{};
    } else {
      pending = pending * s.origin;
      // Links fixed to the root do not move and carry no dynamics for a fixed-base arm.
      if (s.inertia && (!std::isfinite(s.inertia->mass) || s.inertia->mass < 0.0)) {
        fail(chain, "link " + quoted(s.link_name) + " has a negative or non-finite mass");
      }
      if (body >= 0 && s.inertia) {
        BodyInertia& b = model.body[static_cast<std::size_t>(body)];
        b = combine(b, transformed(pending, *s.inertia));
      }
    }
  }
  model.last_to_tip = pending;
  return model;
}

}  // namespace teleloco
