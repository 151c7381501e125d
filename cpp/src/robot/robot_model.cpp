#include "cmaplan/robot/robot_model.hpp"

#include <console_bridge/console.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "cmaplan/errors.hpp"
#include "robot/sin_cos.hpp"

namespace cmaplan {
namespace detail {
const std::map<std::string, std::string>& builtinUrdfs();          // generated from urdf/*.urdf
const std::map<std::string, std::string>& builtinDescriptions();  // and from urdf/*.yaml beside them
}

namespace {

Pose toPose(const urdf::Pose& p) {
  Pose out = Pose::Identity();
  out.translation() << p.position.x, p.position.y, p.position.z;
  out.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                     .normalized()
                     .toRotationMatrix();
  return out;
}

/// Collects what urdfdom reports through console_bridge, so a parse failure can say why.
class CapturingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

urdf::ModelInterfaceSharedPtr parseUrdfOrThrow(const std::string& xml) {
  static std::mutex mutex;  // console_bridge's handler is process-global
  std::lock_guard<std::mutex> lock(mutex);
  CapturingOutput capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    capture.messages += e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw std::invalid_argument("malformed URDF: expected a <robot> document urdfdom can parse, got errors: " +
                                (capture.messages.empty() ? std::string("(none reported)") : capture.messages));
  }
  return model;
}

std::vector<CollisionShape> collisionShapes(const urdf::Link& link) {
  std::vector<CollisionShape> shapes;
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    CollisionShape shape;
    shape.origin = toPose(collision->origin);
    const urdf::Geometry& g = *collision->geometry;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(g);
        shape.type = CollisionShape::Type::Box;
        shape.size << box.dim.x, box.dim.y, box.dim.z;
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cyl = static_cast<const urdf::Cylinder&>(g);
        shape.type = CollisionShape::Type::Cylinder;
        shape.size << cyl.radius, cyl.length, 0.0;
        break;
      }
      case urdf::Geometry::SPHERE: {
        shape.type = CollisionShape::Type::Sphere;
        shape.size << static_cast<const urdf::Sphere&>(g).radius, 0.0, 0.0;
        break;
      }
      case urdf::Geometry::MESH: {
        shape.type = CollisionShape::Type::Mesh;
        shape.mesh = static_cast<const urdf::Mesh&>(g).filename;
        break;
      }
    }
    shapes.push_back(shape);
  }
  return shapes;
}

std::string availableLinks(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::string out;
  for (const auto& l : links) out += (out.empty() ? "" : ", ") + l->name;
  return out;
}

Eigen::Matrix3d axisRotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// urdfdom accepts joints that form a cycle when some other link is left as the root.
[[noreturn]] void throwCycle(const std::string& link) {
  throw std::invalid_argument("malformed URDF: the joints form a cycle through link '" + link +
                              "'; expected a tree (every link the child of at most one joint, none its own ancestor)");
}

/// Throws unless lower <= upper (neither NaN): std::clamp and random sampling need an ordered range.
void requireOrderedLimits(const std::string& joint, double lower, double upper) {
  if (!(lower <= upper)) {
    throw std::invalid_argument("joint '" + joint + "' has lower limit " + std::to_string(lower) +
                                " above upper limit " + std::to_string(upper));
  }
}

/// The joint's unit axis; throws for a zero axis (it would scale instead of rotate).
Eigen::Vector3d unitAxis(const urdf::Joint& joint) {
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!(axis.norm() >= 1e-9)) throw std::invalid_argument("joint '" + joint.name + "' has a zero axis");
  return axis.normalized();
}

/// The transform a chain joint applies at position q.
Pose jointMotion(const ChainJoint& joint, double q) {
  Pose m = Pose::Identity();
  if (joint.type == JointType::Prismatic) {
    m.translation() = joint.axis * q;
  } else {
    m.linear() = axisRotation(joint.axis, q);
  }
  return m;
}

/// out = parent * joint.origin * jointMotion(joint, q), without the general products: the motion of a
/// joint about its frame's z axis (every shipped robot's, and most URDFs') turns two columns. `out`
/// may be `parent`.
void composeJoint(const Pose& parent, const ChainJoint& joint, double q, Pose& out) {
  const Eigen::Matrix3d r = parent.linear() * joint.origin.linear();
  const Eigen::Vector3d t = parent.linear() * joint.origin.translation() + parent.translation();
  out.translation() = t;
  if (joint.type == JointType::Prismatic) {
    out.translation() += r * (joint.axis * q);
    out.linear() = r;
  } else if (joint.axis == Eigen::Vector3d::UnitZ()) {
    double c, s;
    detail::sinCos(q, s, c);
    out.linear().col(0) = c * r.col(0) + s * r.col(1);
    out.linear().col(1) = c * r.col(1) - s * r.col(0);
    out.linear().col(2) = r.col(2);
  } else {
    out.linear() = r * axisRotation(joint.axis, q);
  }
  out.makeAffine();  // the last row, which a frame resized into place does not have yet
}

}  // namespace

namespace {

/// The URDF joints from `base` down to `tip`, in order.
std::vector<urdf::JointSharedPtr> chainJoints(const urdf::LinkConstSharedPtr& base, const urdf::LinkConstSharedPtr& tip,
                                              const RobotModelOptions& options) {
  std::vector<urdf::JointSharedPtr> path;
  std::set<std::string> above_tip;
  for (auto link = tip; link != base; link = link->getParent()) {
    if (!link->parent_joint) {
      throw std::invalid_argument("tip link '" + options.tip_link + "' is not below base link '" + options.base_link +
                                  "' in the URDF tree");
    }
    if (!above_tip.insert(link->name).second) throwCycle(link->name);
    path.push_back(link->parent_joint);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

/// One movable joint of the chain, its origin from the previous chain frame (`origin`).
ChainJoint chainJoint(const urdf::Joint& joint, const Pose& origin) {
  ChainJoint cj;
  cj.name = joint.name;
  switch (joint.type) {
    case urdf::Joint::REVOLUTE: cj.type = JointType::Revolute; break;
    case urdf::Joint::CONTINUOUS: cj.type = JointType::Continuous; break;
    case urdf::Joint::PRISMATIC: cj.type = JointType::Prismatic; break;
    default:
      throw std::invalid_argument("joint '" + joint.name +
                                  "' on the chain has a type cmaplan does not model (expected revolute, "
                                  "continuous, prismatic or fixed)");
  }
  cj.origin = origin;
  cj.axis = unitAxis(joint);
  if (cj.type == JointType::Continuous) {
    cj.lower = -M_PI;
    cj.upper = M_PI;
  } else if (joint.limits) {
    cj.lower = joint.limits->lower;
    cj.upper = joint.limits->upper;
  } else {
    throw std::invalid_argument("joint '" + joint.name + "' has no <limit> element (required for " +
                                "revolute and prismatic joints)");
  }
  requireOrderedLimits(joint.name, cj.lower, cj.upper);
  if (joint.limits) {
    cj.velocity = joint.limits->velocity;
    cj.effort = joint.limits->effort;
  }
  return cj;
}

struct FoldedChain {
  std::vector<ChainJoint> joints;
  std::map<std::string, int> index;  ///< URDF joint name -> index in joints
  Pose tip_offset = Pose::Identity();
};

/// The chain's movable joints with every fixed joint folded into the origin of the next movable one;
/// what remains after the last movable joint is the tip offset.
FoldedChain foldChain(const std::vector<urdf::JointSharedPtr>& path) {
  FoldedChain chain;
  Pose pending = Pose::Identity();
  for (const auto& joint : path) {
    pending = pending * toPose(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) continue;
    chain.index[joint->name] = static_cast<int>(chain.joints.size());
    chain.joints.push_back(chainJoint(*joint, pending));
    pending = Pose::Identity();
  }
  chain.tip_offset = pending;
  return chain;
}

void applyAccelerationLimits(std::vector<ChainJoint>& joints, const std::vector<double>& limits) {
  if (limits.empty()) return;
  if (limits.size() != joints.size()) {
    throw std::invalid_argument("acceleration_limits: expected " + std::to_string(joints.size()) + " values, got " +
                                std::to_string(limits.size()));
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    require(std::isfinite(limits[i]) && limits[i] > 0, "acceleration_limits: expected finite positive values, got " +
                                                           std::to_string(limits[i]) + " for joint '" +
                                                           joints[i].name + "'");
    joints[i].acceleration = limits[i];
  }
}

/// The motion of a joint off the chain (e.g. a gripper finger), held at zero clamped into its limits.
Pose heldJointMotion(const urdf::Joint& joint) {
  if (joint.type == urdf::Joint::FIXED || joint.type == urdf::Joint::FLOATING || joint.type == urdf::Joint::PLANAR) {
    return Pose::Identity();
  }
  ChainJoint held;
  held.type = joint.type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
  held.axis = unitAxis(joint);
  double q = 0.0;
  if (joint.limits && joint.type != urdf::Joint::CONTINUOUS) {
    requireOrderedLimits(joint.name, joint.limits->lower, joint.limits->upper);
    q = std::clamp(0.0, joint.limits->lower, joint.limits->upper);
  }
  return jointMotion(held, q);
}

/// Every link below the base, moving rigidly with the nearest chain frame above it; ordered by chain
/// index, then by name, so that the order does not depend on the URDF's layout.
std::vector<RobotLink> linksBelow(const urdf::LinkConstSharedPtr& base, const std::map<std::string, int>& chain_index) {
  struct Item {
    urdf::LinkConstSharedPtr link;
    int chain_index;
    Pose offset;
  };
  std::vector<RobotLink> links;
  std::vector<Item> stack{{base, 0, Pose::Identity()}};
  std::set<std::string> visited;
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    if (!visited.insert(item.link->name).second) throwCycle(item.link->name);
    RobotLink rl;
    rl.name = item.link->name;
    rl.chain_index = item.chain_index;
    rl.offset = item.offset;
    rl.parent = item.link == base ? "" : item.link->getParent()->name;
    rl.shapes = collisionShapes(*item.link);
    links.push_back(rl);
    for (const auto& child : item.link->child_links) {
      const auto& joint = child->parent_joint;
      const auto it = chain_index.find(joint->name);
      if (it != chain_index.end()) {
        stack.push_back({child, it->second + 1, Pose::Identity()});
      } else {
        const Pose origin = toPose(joint->parent_to_joint_origin_transform);
        stack.push_back({child, item.chain_index, item.offset * origin * heldJointMotion(*joint)});
      }
    }
  }
  std::stable_sort(links.begin(), links.end(), [](const RobotLink& a, const RobotLink& b) {
    return a.chain_index != b.chain_index ? a.chain_index < b.chain_index : a.name < b.name;
  });
  return links;
}

urdf::LinkConstSharedPtr namedLink(const urdf::ModelInterface& model, const std::string& name, const char* role) {
  const auto link = model.getLink(name);
  if (!link) {
    throw std::invalid_argument(std::string("unknown ") + role + " link '" + name + "' in robot '" + model.getName() +
                                "'; links are: " + availableLinks(model));
  }
  return link;
}

}  // namespace

RobotModel RobotModel::fromUrdfString(const std::string& urdf_text, const RobotModelOptions& options) {
  const auto model = parseUrdfOrThrow(urdf_text);
  const auto base = namedLink(*model, options.base_link, "base");
  const auto tip = namedLink(*model, options.tip_link, "tip");
  FoldedChain chain = foldChain(chainJoints(base, tip, options));
  if (chain.joints.empty()) {
    throw std::invalid_argument("the chain from '" + options.base_link + "' to '" + options.tip_link +
                                "' has no movable joint");
  }
  applyAccelerationLimits(chain.joints, options.acceleration_limits);

  RobotModel robot;
  robot.name_ = model->getName();
  robot.urdf_ = urdf_text;
  robot.options_ = options;
  robot.joints_ = std::move(chain.joints);
  robot.tip_offset_ = chain.tip_offset;
  robot.links_ = linksBelow(base, chain.index);
  return robot;
}

RobotModel RobotModel::fromUrdfFile(const std::string& path, const RobotModelOptions& options) {
  std::ifstream in(path);
  if (!in) throw FileNotFound("cannot read URDF file '" + path + "': no such file or not readable");
  std::stringstream text;
  text << in.rdbuf();
  return fromUrdfString(text.str(), options);
}

std::vector<std::string> RobotModel::builtinNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : detail::builtinUrdfs()) names.push_back(name);
  return names;
}

const std::string& RobotModel::builtinUrdf(const std::string& name) {
  const auto& table = detail::builtinUrdfs();
  const auto it = table.find(name);
  if (it == table.end()) {
    std::string known;
    for (const auto& n : builtinNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown built-in robot '" + name + "'; expected one of: " + known);
  }
  return it->second;
}

namespace {

/// The top-level `key: value` lines of a robot description (YAML's block mapping, one line each, as
/// the shipped descriptions write it), comments and nested keys left out. The Python driver reads the
/// whole file with its schema; the C++ library needs only the chain and the acceleration limits.
std::map<std::string, std::string> topLevelKeys(const std::string& text) {
  std::map<std::string, std::string> keys;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    const size_t colon = line.find(':');
    if (line.empty() || line[0] == ' ' || colon == std::string::npos) continue;
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    keys[line.substr(0, colon)] = value;
  }
  return keys;
}

/// A flow list of numbers, `[1.5, 2, 3e1]`; throws std::invalid_argument naming `what`.
std::vector<double> numberList(const std::string& value, const std::string& what) {
  if (value.size() < 2 || value.front() != '[' || value.back() != ']') {
    throw std::invalid_argument(what + ": expected a list of numbers [a, b, ...], got '" + value + "'");
  }
  std::vector<double> numbers;
  std::istringstream items(value.substr(1, value.size() - 2));
  std::string item;
  while (std::getline(items, item, ',')) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos) {  // stod counts leading blanks
      throw std::invalid_argument(what + ": expected a number, got '" + item + "'");
    }
    numbers.push_back(x);
  }
  return numbers;
}

}  // namespace

RobotModel RobotModel::builtin(const std::string& name) {
  const std::string& urdf = builtinUrdf(name);  // throws with the list of known names
  // The chain and the acceleration limits (URDF carries none) come from the description beside the
  // URDF, urdf/<name>.yaml, compiled in with it.
  const std::string where = "built-in robot '" + name + "': urdf/" + name + ".yaml";
  const auto keys = topLevelKeys(detail::builtinDescriptions().at(name));
  RobotModelOptions options;
  for (const char* key : {"base_link", "tip_link"}) {
    const auto it = keys.find(key);
    if (it == keys.end() || it->second.empty()) {
      throw std::invalid_argument(where + " names no " + key + " (the chain the planner uses)");
    }
    (std::string(key) == "base_link" ? options.base_link : options.tip_link) = it->second;
  }
  if (const auto it = keys.find("acceleration_limits"); it != keys.end()) {
    options.acceleration_limits = numberList(it->second, where + ": acceleration_limits");
  }
  try {
    return fromUrdfString(urdf, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
}

std::vector<std::string> RobotModel::jointNames() const {
  std::vector<std::string> names;
  for (const auto& j : joints_) names.push_back(j.name);
  return names;
}

int RobotModel::linkIndex(const std::string& link) const {
  for (size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == link) return static_cast<int>(i);
  }
  std::string known;
  for (const auto& l : links_) known += (known.empty() ? "" : ", ") + l.name;
  throw std::invalid_argument("unknown link '" + link + "'; links of this chain are: " + known);
}

Eigen::VectorXd RobotModel::lowerLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].lower;
  return v;
}

Eigen::VectorXd RobotModel::upperLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].upper;
  return v;
}

Eigen::VectorXd RobotModel::velocityLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].velocity;
  return v;
}

Eigen::VectorXd RobotModel::accelerationLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].acceleration;
  return v;
}

bool RobotModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!(q[i] >= joints_[i].lower - tolerance && q[i] <= joints_[i].upper + tolerance)) return false;
  }
  return true;
}

RobotModel RobotModel::withTool(const Pose& tool) const {
  RobotModel copy = *this;
  copy.options_.tool = tool;
  return copy;
}

RobotModel RobotModel::withBasePose(const Pose& base_pose) const {
  RobotModel copy = *this;
  copy.options_.base_pose = base_pose;
  return copy;
}

void RobotModel::checkConfiguration(const Eigen::VectorXd& q, const char* what) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(dof()) + " joint values, got " +
                                std::to_string(q.size()));
  }
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i])) {
      throw std::invalid_argument(std::string(what) + ": expected finite joint values, got " + std::to_string(q[i]) +
                                  " for joint '" + joints_[i].name + "'");
    }
  }
}

void RobotModel::chainFrames(const Eigen::VectorXd& q, std::vector<Pose>& frames) const {
  assert(q.size() == dof());
  frames.resize(joints_.size() + 1);
  frames[0] = options_.base_pose;
  for (size_t i = 0; i < joints_.size(); ++i) composeJoint(frames[i], joints_[i], q[i], frames[i + 1]);
}

std::pair<Eigen::Vector3d, double> RobotModel::reachSphere() const {
  const Eigen::Vector3d centre = options_.base_pose * (joints_.empty() ? Eigen::Vector3d::Zero()
                                                                        : Eigen::Vector3d(joints_[0].origin.translation()));
  double radius = tip_offset_.translation().norm();
  for (size_t k = 0; k < joints_.size(); ++k) {
    if (joints_[k].type == JointType::Prismatic) return {centre, std::numeric_limits<double>::infinity()};
    if (k > 0) radius += joints_[k].origin.translation().norm();
  }
  return {centre, radius};
}

Pose RobotModel::toolPose(const Eigen::VectorXd& q) const {
  assert(q.size() == dof());
  Pose t = options_.base_pose;
  for (size_t i = 0; i < joints_.size(); ++i) composeJoint(t, joints_[i], q[i], t);  // in place
  return t * tip_offset_ * options_.tool;
}

void RobotModel::linkPoses(const Eigen::VectorXd& q, std::vector<Pose>& poses) const {
  thread_local std::vector<Pose> frames;
  chainFrames(q, frames);
  poses.resize(links_.size());
  for (size_t i = 0; i < links_.size(); ++i) poses[i] = frames[links_[i].chain_index] * links_[i].offset;
}

Pose RobotModel::linkPose(const Eigen::VectorXd& q, const std::string& link) const {
  const RobotLink& l = links_[linkIndex(link)];
  std::vector<Pose> frames;
  chainFrames(q, frames);
  return frames[l.chain_index] * l.offset;
}

void RobotModel::toolPoseAndJacobian(const Eigen::VectorXd& q, Pose& tool, Jacobian& jac) const {
  thread_local std::vector<Pose> frames;
  chainFrames(q, frames);
  tool = frames.back() * tip_offset_ * options_.tool;
  jac.resize(6, dof());
  const Eigen::Vector3d p = tool.translation();
  for (int i = 0; i < dof(); ++i) {
    // Joint i's axis sits in the frame after its motion (the motion leaves its own axis unchanged).
    const Eigen::Vector3d z = frames[i + 1].linear() * joints_[i].axis;
    if (joints_[i].type == JointType::Prismatic) {
      jac.col(i) << z, Eigen::Vector3d::Zero();
    } else {
      jac.col(i) << z.cross(p - frames[i + 1].translation()), z;
    }
  }
}

Jacobian RobotModel::jacobian(const Eigen::VectorXd& q) const {
  Pose tool;
  Jacobian jac;
  toolPoseAndJacobian(q, tool, jac);
  return jac;
}

}  // namespace cmaplan
