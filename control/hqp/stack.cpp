#include "control/hqp/stack.h"

#include <cmath>

#include "control/hqp/tasks.h"
#include "control/model/indices.h"

namespace teleloco {
namespace {
std::size_t index(TaskKind kind) { return static_cast<std::size_t>(kind); }

/// What of the model update the stack reads: H and m_d only for an eq. 16 task.
ModelParts partsRead(const StackSettings& settings) {
  bool dynamic = false;
  for (int k = 0; k < settings.level_count; ++k) {
    const LevelSettings& ls = settings.levels[static_cast<std::size_t>(k)];
    for (int t = 0; t < ls.task_count; ++t) {
      dynamic = dynamic || ls.tasks[static_cast<std::size_t>(t)].kind == TaskKind::kDynamicManipulability;
    }
  }
  return ModelParts{.inertia = dynamic, .operational_space = false, .dynamic_manipulability = dynamic};
}
}  // namespace

const char* toString(TaskKind kind) {
  switch (kind) {
    case TaskKind::kClikPose: return "clik_pose";
    case TaskKind::kClikPosition: return "clik_position";
    case TaskKind::kClikOrientation: return "clik_orientation";
    case TaskKind::kJointRange: return "joint_range";
    case TaskKind::kPosture: return "posture";
    case TaskKind::kManipulability: return "manipulability";
    case TaskKind::kRegularisation: return "regularisation";
    case TaskKind::kDynamicManipulability: return "dynamic_manipulability";
  }
  return "unknown";
}

StackSettings StackSettings::paperDefaults() {
  StackSettings s;
  s.level_count = 3;
  s.levels[0].task_count = 1;
  s.levels[0].tasks[0] = {TaskKind::kClikPose, 1.0, 20.0, VecN::Zero()};
  s.levels[1].task_count = 2;
  s.levels[1].tasks[0] = {TaskKind::kJointRange, 1.0, 0.2, VecN::Zero()};
  // Eq. 15's row (coefficients Δt ∇m ~ 1e-4, hence the weight), its demand capped at a
  // gradient-ascent step of 50 rad²/s: as printed it runs joint 2 in a relay (tasks.h).
  s.levels[1].tasks[1] = {TaskKind::kManipulability, 1e9, 1.0, VecN::Zero(), 50.0};
  s.levels[2].task_count = 1;
  s.levels[2].tasks[0] = {TaskKind::kRegularisation, 1.0, 1.0, VecN::Zero()};
  s.qdd_max << 15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0;
  return s;
}

std::string validate(const StackSettings& s, const Model& model) {
  if (!(s.dt > 0.0 && s.dt <= 0.1)) return "dt must be in (0, 0.1] s";
  if (s.level_count < 1 || s.level_count > hqp::kMaxLevels) {
    return "the stack needs 1 to " + std::to_string(hqp::kMaxLevels) + " levels";
  }
  if (!(s.qdd_max.array() > 0.0).all() || !s.qdd_max.allFinite()) {
    return "qdd_max must be positive and finite for every joint";
  }
  if (s.solver.max_iterations < 1 || s.solver.max_iterations > 10000) {
    return "max_iterations must be in [1, 10000]";
  }
  if (!(s.solver.rank_tolerance > 0.0 && s.solver.rank_tolerance < 1e-2)) {
    return "rank_tolerance must be in (0, 0.01)";
  }
  for (int k = 0; k < s.level_count; ++k) {
    const LevelSettings& level = s.levels[static_cast<std::size_t>(k)];
    const std::string where = "level " + std::to_string(k + 1);
    if (level.task_count < 1 || level.task_count > kMaxTasksPerLevel) {
      return where + ": needs 1 to " + std::to_string(kMaxTasksPerLevel) + " tasks";
    }
    if (!(level.damping >= 0.0 && level.damping <= 10.0)) return where + ": damping must be in [0, 10]";
    int rows = 0;
    for (int t = 0; t < level.task_count; ++t) {
      const TaskSettings& task = level.tasks[static_cast<std::size_t>(t)];
      const std::string what = where + ", task " + toString(task.kind);
      if (!(task.weight > 0.0 && task.weight <= 1e12)) return what + ": weight must be in (0, 1e12]";
      if (!(task.gain > 0.0 && task.gain <= 1e4)) return what + ": gain must be in (0, 1e4] 1/s";
      if (!(task.ascent_gain > 0.0)) return what + ": ascent_gain must be > 0 rad²/s (∞: eq. 15 as printed)";
      if (task.kind == TaskKind::kPosture &&
          ((task.posture - model.q_min).minCoeff() < 0.0 || (model.q_max - task.posture).minCoeff() < 0.0)) {
        return what + ": the posture is outside the joint limits";
      }
      switch (task.kind) {
        case TaskKind::kClikPose: rows += 6; break;
        case TaskKind::kClikPosition:
        case TaskKind::kClikOrientation: rows += 3; break;
        case TaskKind::kManipulability:
        case TaskKind::kDynamicManipulability: rows += 1; break;
        default: rows += kDof; break;
      }
    }
    if (rows > hqp::kMaxRows) {
      return where + ": " + std::to_string(rows) + " rows exceed the capacity of " +
             std::to_string(hqp::kMaxRows);
    }
  }
  return {};
}

TaskStack::TaskStack(const Model& model, const StackSettings& settings)
    : model_(model),
      settings_(settings),
      limits_(kinematicLimits(model, settings.qdd_max)),
      solver_(settings.solver),
      model_parts_(partsRead(settings)) {
  enabled_.fill(true);
}

void TaskStack::setEnabled(TaskKind kind, bool enabled) { enabled_[index(kind)] = enabled; }

bool TaskStack::addTask(int level, const TaskSettings& task, const Data& data,
                        const TipReference& reference, double dt) {
  const double w = task.weight;
  switch (task.kind) {
    case TaskKind::kClikPose: {
      Jacobian A;
      Vec6 b;
      clikPoseTask(data, reference.pose, reference.twist, Vec6::Constant(task.gain), A, b);
      return problem_.addTask(level, A, b, w);
    }
    case TaskKind::kClikPosition:
    case TaskKind::kClikOrientation: {
      Eigen::Matrix<double, 3, kDof> A;
      Vec3 b;
      if (task.kind == TaskKind::kClikPosition) {
        clikPositionTask(data, reference.pose.p, reference.twist.head<3>(), Vec3::Constant(task.gain), A, b);
      } else {
        clikOrientationTask(data, reference.pose.R, reference.twist.tail<3>(), Vec3::Constant(task.gain), A, b);
      }
      return problem_.addTask(level, A, b, w);
    }
    case TaskKind::kJointRange:
    case TaskKind::kPosture: {
      MatN A;
      VecN b;
      const VecN target = task.kind == TaskKind::kPosture ? task.posture : midRange(model_);
      jointRangeTask(model_, data.q, target, task.gain, A, b);
      return problem_.addTask(level, A, b, w);
    }
    case TaskKind::kManipulability:
    case TaskKind::kDynamicManipulability: {
      Eigen::Matrix<double, 1, kDof> A;
      double b = 0.0;
      if (task.kind == TaskKind::kManipulability) {
        manipulabilityTask(data.m, data.grad_m, dt, task.ascent_gain, A, b);
      } else {
        manipulabilityTask(data.m_dyn, dynamicManipulabilityGradient(model_, data), dt, task.ascent_gain, A, b);
      }
      return problem_.addTask(level, A, Eigen::Matrix<double, 1, 1>(b), w);
    }
    case TaskKind::kRegularisation: {
      MatN A;
      VecN b;
      regularisationTask(model_, A, b);
      return problem_.addTask(level, A, b, w);
    }
  }
  return false;
}

const hqp::Result& TaskStack::update(const Data& data, const TipReference& reference,
                                     const VecN& qd_previous, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    // No box can be built for such a step (the executive clamps dt, so this is a bug upstream).
    rejected_.status = hqp::Status::kInvalidProblem;
    rejected_.x.setZero();
    return rejected_;
  }
  // One Δt for the whole tick: the box and eq. 15 use the step q̇* is integrated over.
  kinematicVelocityBox(limits_, data.q, qd_previous, dt, box_);
  problem_.lower = box_.lower;
  problem_.upper = box_.upper;
  problem_.clearLevels();
  int level = 0;
  for (int k = 0; k < settings_.level_count; ++k) {
    const LevelSettings& ls = settings_.levels[static_cast<std::size_t>(k)];
    bool any = false;
    for (int t = 0; t < ls.task_count; ++t) {
      const TaskSettings& task = ls.tasks[static_cast<std::size_t>(t)];
      if (!enabled_[index(task.kind)]) continue;
      // Capacities were checked by validate(); a failure here cannot happen.
      any = addTask(level, task, data, reference, dt) || any;
    }
    if (any) {
      problem_.levels[static_cast<std::size_t>(level)].damping = ls.damping;
      ++level;
    }
  }
  return solver_.solve(problem_);
}

}  // namespace teleloco
