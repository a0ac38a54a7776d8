#include "control/hqp/stack_config.h"

#include "control/config/yaml_reader.h"

namespace teleloco {
namespace {

TaskKind taskKind(const YamlReader& r, const YAML::Node& node, const std::string& key) {
  const std::string name = node.IsScalar() ? node.Scalar() : "";
  for (TaskKind k : {TaskKind::kClikPose, TaskKind::kClikPosition, TaskKind::kClikOrientation,
                     TaskKind::kJointRange, TaskKind::kPosture, TaskKind::kManipulability,
                     TaskKind::kRegularisation, TaskKind::kDynamicManipulability}) {
    if (name == toString(k)) return k;
  }
  r.fail(key, "unknown task '" + name +
                  "' (clik_pose, clik_position, clik_orientation, joint_range, posture, "
                  "manipulability, dynamic_manipulability, regularisation)");
}

bool isManipulability(TaskKind k) {
  return k == TaskKind::kManipulability || k == TaskKind::kDynamicManipulability;
}

bool needsGain(TaskKind k) { return !isManipulability(k) && k != TaskKind::kRegularisation; }

}  // namespace

StackSettings parseStackSettings(const std::string& yaml, const std::string& source,
                                 const Model& model) {
  const YamlReader r(source);
  const YAML::Node root = r.parse(yaml);
  r.onlyKeys(root, "", {"dt", "qdd_max", "solver", "levels"});
  StackSettings s;
  s.dt = r.number(r.required(root, "dt", "dt"), "dt");
  s.qdd_max = r.joints(r.required(root, "qdd_max", "qdd_max"), "qdd_max");
  if (const YAML::Node solver = root["solver"]) {
    r.onlyKeys(solver, "solver", {"max_iterations", "rank_tolerance"});
    if (solver["max_iterations"]) {
      s.solver.max_iterations = r.integer(solver["max_iterations"], "solver.max_iterations");
    }
    if (solver["rank_tolerance"]) {
      s.solver.rank_tolerance = r.number(solver["rank_tolerance"], "solver.rank_tolerance");
    }
  }
  const YAML::Node levels = r.required(root, "levels", "levels");
  if (!levels.IsSequence() || levels.size() < 1 || levels.size() > hqp::kMaxLevels) {
    r.fail("levels", "expected a list of 1 to " + std::to_string(hqp::kMaxLevels) + " levels");
  }
  s.level_count = static_cast<int>(levels.size());
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const std::string lkey = "levels[" + std::to_string(k) + "]";
    const YAML::Node level = levels[k];
    r.onlyKeys(level, lkey, {"damping", "tasks"});
    LevelSettings& ls = s.levels[k];
    if (level["damping"]) ls.damping = r.number(level["damping"], lkey + ".damping");
    const YAML::Node tasks = r.required(level, "tasks", lkey + ".tasks");
    if (!tasks.IsSequence() || tasks.size() < 1 || tasks.size() > kMaxTasksPerLevel) {
      r.fail(lkey + ".tasks", "expected a list of 1 to " + std::to_string(kMaxTasksPerLevel) + " tasks");
    }
    ls.task_count = static_cast<int>(tasks.size());
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const std::string tkey = lkey + ".tasks[" + std::to_string(t) + "]";
      const YAML::Node task = tasks[t];
      r.onlyKeys(task, tkey, {"task", "weight", "gain", "ascent_gain", "posture"});
      TaskSettings& ts = ls.tasks[t];
      ts.kind = taskKind(r, r.required(task, "task", tkey + ".task"), tkey + ".task");
      ts.weight = r.number(r.required(task, "weight", tkey + ".weight"), tkey + ".weight");
      if (needsGain(ts.kind)) {
        ts.gain = r.number(r.required(task, "gain", tkey + ".gain"), tkey + ".gain");
      } else if (task["gain"]) {
        r.fail(tkey + ".gain", std::string("a ") + toString(ts.kind) + " task has no gain");
      }
      if (isManipulability(ts.kind)) {
        if (task["ascent_gain"]) ts.ascent_gain = r.number(task["ascent_gain"], tkey + ".ascent_gain");
      } else if (task["ascent_gain"]) {
        r.fail(tkey + ".ascent_gain", "only a manipulability task has an ascent_gain");
      }
      if (ts.kind == TaskKind::kPosture) {
        ts.posture = r.joints(r.required(task, "posture", tkey + ".posture"), tkey + ".posture");
      } else if (task["posture"]) {
        r.fail(tkey + ".posture", "only a posture task has a posture");
      }
    }
  }
  const std::string problem = validate(s, model);
  if (!problem.empty()) throw ConfigError(source + ": " + problem);
  return s;
}

StackSettings loadStackSettings(const std::string& path, const Model& model) {
  return parseStackSettings(YamlReader::readFile(path), path, model);
}

}  // namespace teleloco
