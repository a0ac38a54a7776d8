#include "control/model/urdf_loader.h"

#include <console_bridge/console.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

namespace teleloco {
namespace {

/// Collects urdfdom's console messages so they become part of our error instead of loose
/// lines on stderr.
class MessageCollector : public console_bridge::OutputHandler {
 public:
  MessageCollector() { console_bridge::useOutputHandler(this); }
  ~MessageCollector() override { console_bridge::restorePreviousOutputHandler(); }
  MessageCollector(const MessageCollector&) = delete;
  MessageCollector& operator=(const MessageCollector&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Pose toPose(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  Pose out;
  out.R = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  out.p = Vec3(pose.position.x, pose.position.y, pose.position.z);
  return out;
}

std::optional<BodyInertia> toInertia(const urdf::Link& link) {
  if (!link.inertial) return std::nullopt;
  const urdf::Inertial& in = *link.inertial;
  Mat3 I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Pose origin = toPose(in.origin);
  return BodyInertia{in.mass, origin.p, origin.R * I * origin.R.transpose()};
}

const char* typeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

SegmentDescription toSegment(const urdf::Joint& joint, const urdf::Link& child) {
  SegmentDescription s;
  s.joint_name = joint.name;
  s.type_name = typeName(joint.type);
  s.type = joint.type == urdf::Joint::REVOLUTE ? SegmentDescription::Type::kRevolute
           : joint.type == urdf::Joint::FIXED  ? SegmentDescription::Type::kFixed
                                               : SegmentDescription::Type::kOther;
  s.origin = toPose(joint.parent_to_joint_origin_transform);
  s.axis = Vec3(joint.axis.x, joint.axis.y, joint.axis.z);
  if (joint.limits) {
    s.limits = JointLimits{joint.limits->lower, joint.limits->upper, joint.limits->velocity,
                           joint.limits->effort};
  }
  if (joint.dynamics) s.damping = joint.dynamics->damping;
  s.link_name = child.name;
  s.inertia = toInertia(child);
  return s;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open the model file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string onlyLeaf(const std::string& path, const urdf::ModelInterface& urdf) {
  std::vector<std::string> leaves;
  for (const auto& [name, link] : urdf.links_) {
    if (link->child_links.empty()) leaves.push_back(name);
  }
  std::sort(leaves.begin(), leaves.end());
  if (leaves.size() != 1) {
    std::string list;
    for (const std::string& l : leaves) list += (list.empty() ? "" : ", ") + l;
    throw ModelError(path + ": the model has " + std::to_string(leaves.size()) +
                     " leaf links (" + list + "); name the tip link");
  }
  return leaves.front();
}

/// Owns urdfdom's tree and frees it whole. urdfdom accepts a joint whose parent is its own child
/// (a loop); its links own their children through shared pointers, so a loop would keep itself
/// alive: the children are let go first (found by the fuzzer, tests/fuzz/corpus/urdf).
struct UrdfTree {
  urdf::ModelInterfaceSharedPtr model;
  ~UrdfTree() {
    if (!model) return;
    for (const auto& named : model->links_) named.second->child_links.clear();
  }
};

}  // namespace

ChainDescription readUrdfChain(const std::string& path, const UrdfChainOptions& options) {
  const std::string xml = readFile(path);
  UrdfTree tree;
  {
    MessageCollector messages;
    tree.model = urdf::parseURDF(xml);
    if (!tree.model) {
      throw ModelError(path + ": not a valid URDF" +
                       (messages.text().empty() ? std::string() : ": " + messages.text()));
    }
  }
  const urdf::ModelInterface* urdf = tree.model.get();
  ChainDescription chain;
  chain.source = path;
  chain.gravity = options.gravity;
  chain.root_link = options.root_link.empty() ? urdf->getRoot()->name : options.root_link;
  chain.tip_link = options.tip_link.empty() ? onlyLeaf(path, *urdf) : options.tip_link;
  for (const std::string& name : {chain.root_link, chain.tip_link}) {
    if (!urdf->getLink(name)) throw ModelError(path + ": there is no link named '" + name + "'");
  }

  // Walk from the tip up to the root; the segments come out reversed. A walk longer than the
  // model has links went round a loop.
  for (urdf::LinkConstSharedPtr link = urdf->getLink(chain.tip_link);
       link->name != chain.root_link; link = link->getParent()) {
    if (chain.segments.size() >= urdf->links_.size()) {
      throw ModelError(path + ": the links above '" + chain.tip_link + "' form a loop (a link is its own ancestor)");
    }
    if (!link->getParent() || !link->parent_joint) {
      throw ModelError(path + ": there is no path from root link '" + chain.root_link +
                       "' to tip link '" + chain.tip_link + "'");
    }
    chain.segments.push_back(toSegment(*link->parent_joint, *link));
  }
  std::reverse(chain.segments.begin(), chain.segments.end());
  return chain;
}

Model loadUrdfModel(const std::string& path, const UrdfChainOptions& options) {
  return buildModel(readUrdfChain(path, options));
}

}  // namespace teleloco
