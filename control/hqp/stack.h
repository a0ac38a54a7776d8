#pragma once
/// @file stack.h
/// The follower arm's stack of tasks (paper Sec. II-E), built each tick from the model and
/// solved by the HQP: by default level 1 CLIK (eq. 7); level 2 joint range availability (eq. 8)
/// and manipulability (eq. 15) weighted together; level 3 regularisation (eq. 10); the combined
/// kinematic box (eq. 17) at every level. Levels, tasks, weights and gains come from
/// StackSettings (loaded from YAML at start-up, see stack_config.h).

#include <array>
#include <limits>
#include <string>

#include "control/hqp/kinematic_box.h"
#include "control/hqp/problem.h"
#include "control/hqp/solver.h"
#include "control/model/data.h"
#include "control/model/model.h"
#include "control/model/update.h"

namespace teleloco {

enum class TaskKind : unsigned char {
  kClikPose,         ///< eq. 7, 6 rows
  kClikPosition,     ///< eq. 7, translation only, 3 rows
  kClikOrientation,  ///< eq. 7, rotation only, 3 rows
  kJointRange,       ///< eq. 8 towards mid-range, 7 rows
  kPosture,          ///< eq. 8 towards a target posture, 7 rows
  kManipulability,   ///< eq. 15, 1 row
  kRegularisation,   ///< eqs. 9–10, 7 rows
  kDynamicManipulability,  ///< eq. 16 in the form of eq. 15, 1 row
};
inline constexpr int kTaskKinds = 8;

const char* toString(TaskKind kind);

inline constexpr int kMaxTasksPerLevel = 4;

struct TaskSettings {
  TaskKind kind = TaskKind::kRegularisation;
  double weight = 1.0;            ///< soft priority inside the level, > 0
  double gain = 1.0;              ///< CLIK K_p or joint-range gain [1/s], > 0
  VecN posture = VecN::Zero();    ///< target of kPosture [rad]
  /// A manipulability task's gradient-ascent gain [rad²/s], > 0; ∞: eq. 15 as printed (tasks.h).
  double ascent_gain = std::numeric_limits<double>::infinity();
};

struct LevelSettings {
  std::array<TaskSettings, kMaxTasksPerLevel> tasks{};
  int task_count = 0;
  double damping = 0.0;           ///< per-level damping of the HQP (≥ 0)
};

struct StackSettings {
  std::array<LevelSettings, hqp::kMaxLevels> levels{};
  int level_count = 0;
  double dt = 1e-3;               ///< nominal control period [s]; each tick uses its own Δt
  VecN qdd_max = VecN::Constant(10.0);  ///< acceleration limits of eq. 17 [rad/s²]
  hqp::Settings solver{};

  /// The paper's stack with sensible Panda gains.
  static StackSettings paperDefaults();
};

/// Empty if the settings are usable, else what is wrong (names the level and task).
std::string validate(const StackSettings& settings, const Model& model);

/// The pose the CLIK tasks track this tick, with its feed-forward twist (root frame).
struct TipReference {
  Pose pose;
  Vec6 twist = Vec6::Zero();  ///< (v, ω) [m/s, rad/s]
};

class TaskStack {
 public:
  /// settings must pass validate(); the model must outlive the stack.
  TaskStack(const Model& model, const StackSettings& settings);

  /// Builds the stack from data (updateModel at the measured q) and solves it. qd_previous is
  /// the velocity of the reference over the last tick for the acceleration bound: the last
  /// command q̇*(t − Δt), or what of it the joint reference realised. dt is the tick's Δt [s], the one
  /// q̇* will be integrated over: the box of eq. 17 and the manipulability rows of eqs. 15–16
  /// use it. Returns the solver's result: result.x is q̇* [rad/s]. A dt that is not finite and
  /// positive builds nothing and returns status kInvalidProblem with x = 0. Allocation-free.
  const hqp::Result& update(const Data& data, const TipReference& reference,
                            const VecN& qd_previous, double dt);
  /// The same at the nominal period settings.dt.
  const hqp::Result& update(const Data& data, const TipReference& reference,
                            const VecN& qd_previous) {
    return update(data, reference, qd_previous, settings_.dt);
  }

  /// What of the model update the configured stack reads: the inertia and m_d only if it has
  /// an eq. 16 task (enabled or not), never the operational space.
  ModelParts modelParts() const { return model_parts_; }

  /// Switches every task of a kind on or off at run time (e.g. manipulability for the paper's
  /// comparison); a level left without tasks is skipped.
  void setEnabled(TaskKind kind, bool enabled);

  const hqp::Problem& problem() const { return problem_; }
  const VelocityBox& box() const { return box_; }
  void resetWarmStart() { solver_.reset(); }

 private:
  bool addTask(int level, const TaskSettings& task, const Data& data,
               const TipReference& reference, double dt);

  const Model& model_;
  StackSettings settings_;
  KinematicLimits limits_;
  std::array<bool, kTaskKinds> enabled_{};
  hqp::Problem problem_;
  hqp::Solver solver_;
  VelocityBox box_;
  hqp::Result rejected_{};  ///< the answer to a tick with an unusable dt
  ModelParts model_parts_;  ///< from the settings, at construction
};

}  // namespace teleloco
