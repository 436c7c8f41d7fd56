// Reads a serial chain out of a URDF with urdfdom, and turns urdfdom's console messages and
// silent acceptances into errors that name the file and the problem.
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "avt/base/input_file.h"
#include "avt/base/error.h"
#include "avt/kinematics/chain.h"

namespace avt::kinematics {

namespace {

// Collects what urdfdom reports through console_bridge while one URDF is parsed, instead of
// letting it print to stderr. console_bridge's handler is process-wide, hence the mutex.
class CapturedConsole : public console_bridge::OutputHandler {
 public:
  CapturedConsole() { console_bridge::useOutputHandler(this); }
  ~CapturedConsole() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    if (!messages_.empty()) messages_ += "; ";
    std::string trimmed = text;
    while (!trimmed.empty() && (trimmed.back() == '\n' || trimmed.back() == ' ')) trimmed.pop_back();
    messages_ += trimmed;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

std::mutex& ParseMutex() {
  static std::mutex mutex;
  return mutex;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond quat(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  X.linear() = quat.normalized().toRotationMatrix();
  return X;
}

}  // namespace

class UrdfChainBuilder {
 public:
  static Chain Build(std::string_view xml, const std::string& file, const std::string& base_link,
                     const std::string& tip_link, int expected_joints) {
    auto fail = [&](const std::string& field, const std::string& reason) -> ConfigError {
      return ConfigError(file, field, reason);
    };

    if (xml.find_first_not_of(" \t\r\n") == std::string_view::npos) {
      throw fail("", "the URDF is empty");
    }
    size_t bad = 0;
    if (!IsValidUtf8(xml, &bad)) {
      throw fail("", "not valid UTF-8 text (byte " + std::to_string(bad) + "): not a URDF");
    }
    urdf::ModelInterfaceSharedPtr model;
    std::string messages;
    {
      std::lock_guard<std::mutex> lock(ParseMutex());
      CapturedConsole console;
      model = urdf::parseURDF(std::string(xml));
      messages = console.messages();
    }
    if (!model) {
      throw fail("", "not a valid URDF" + (messages.empty() ? std::string() : ": " + messages));
    }

    // urdfdom keeps the last parent when a link is the child of two joints: a loop or a second
    // parent would silently vanish, so look for it ourselves.
    std::map<std::string, std::string> parent_joint_of;
    for (const auto& [name, joint] : model->joints_) {
      auto [it, inserted] = parent_joint_of.emplace(joint->child_link_name, name);
      if (!inserted) {
        throw fail("link '" + joint->child_link_name + "'",
                   "is the child of two joints ('" + it->second + "' and '" + name +
                       "'): a URDF must be a tree (kinematic loop)");
      }
    }

    if (!model->getLink(base_link)) {
      throw fail("base_link", "no link named '" + base_link + "' in the URDF");
    }
    urdf::LinkConstSharedPtr tip = model->getLink(tip_link);
    if (!tip) throw fail("tip_link", "no link named '" + tip_link + "' in the URDF");

    // Walk up from the tip to the base.
    std::vector<urdf::JointConstSharedPtr> path;
    urdf::LinkConstSharedPtr link = tip;
    while (link->name != base_link) {
      urdf::JointConstSharedPtr joint = link->parent_joint;
      if (!joint) {
        throw fail("tip_link", "link '" + tip_link + "' is not below base link '" + base_link +
                                   "' (its chain ends at the root link '" + link->name + "')");
      }
      path.push_back(joint);
      if (path.size() > model->joints_.size()) {
        throw fail("joint '" + joint->name + "'", "the chain loops back on itself");
      }
      link = model->getLink(joint->parent_link_name);
      if (!link) {
        throw fail("joint '" + joint->name + "'",
                   "parent link '" + joint->parent_link_name + "' does not exist");
      }
    }

    Chain chain;
    chain.base_link_ = base_link;
    chain.tip_link_ = tip_link;
    chain.source_ = file;
    Eigen::Isometry3d X_pending = Eigen::Isometry3d::Identity();  // fixed joints since last moving
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const urdf::Joint& uj = **it;
      const std::string field = "joint '" + uj.name + "'";
      const Eigen::Isometry3d X_origin = ToIsometry(uj.parent_to_joint_origin_transform);
      if (!X_origin.matrix().allFinite()) throw fail(field, "origin is not finite");
      if (uj.type == urdf::Joint::FIXED) {
        X_pending = X_pending * X_origin;
        continue;
      }
      if (uj.type == urdf::Joint::FLOATING || uj.type == urdf::Joint::PLANAR ||
          uj.type == urdf::Joint::UNKNOWN) {
        throw fail(field, "floating, planar or unknown joints cannot be part of a serial chain");
      }
      if (chain.num_joints_ == kMaxJoints) {
        throw fail(field, "the chain has more than " + std::to_string(kMaxJoints) +
                              " moving joints, the most avteleop supports");
      }
      Joint j;
      j.name = uj.name;
      j.X_PJ = X_pending * X_origin;
      j.origin_rotation_identity = j.X_PJ.linear() == Eigen::Matrix3d::Identity();
      {
        const Eigen::Vector3d t = j.X_PJ.translation();
        const int nonzero = (t.x() != 0.0) + (t.y() != 0.0) + (t.z() != 0.0);
        if (nonzero <= 1) j.translation_axis = static_cast<int8_t>(t.y() != 0.0 ? 1 : (t.z() != 0.0 ? 2 : 0));
      }
      X_pending = Eigen::Isometry3d::Identity();
      Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) throw fail(field, "axis is zero or not finite");
      j.axis_J = axis.normalized();
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::abs(j.axis_J[k]) - 1.0) < 1e-12) {
          j.axis_index = static_cast<int8_t>(k);
          j.axis_sign = j.axis_J[k] > 0 ? 1.0 : -1.0;
          j.axis_J = Eigen::Vector3d::Unit(k) * j.axis_sign;
        }
      }
      if (uj.type == urdf::Joint::CONTINUOUS) {
        j.type = JointType::kContinuous;
        j.lower = -std::numeric_limits<double>::infinity();
        j.upper = std::numeric_limits<double>::infinity();
      } else {
        j.type = uj.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
        if (!uj.limits) throw fail(field, "has no <limit> element");
        j.lower = uj.limits->lower;
        j.upper = uj.limits->upper;
        if (!(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper)) {
          throw fail(field, "position limits must be finite with lower < upper");
        }
      }
      if (!uj.limits || !(uj.limits->velocity > 0.0) || !std::isfinite(uj.limits->velocity)) {
        throw fail(field, "needs a positive, finite velocity limit (<limit velocity=...>): the "
                          "controller never exceeds it");
      }
      j.velocity = uj.limits->velocity;
      j.effort = uj.limits->effort;
      chain.joints_[static_cast<size_t>(chain.num_joints_++)] = std::move(j);
    }
    chain.X_LT_ = X_pending;

    if (chain.num_joints_ == 0) {
      throw fail("tip_link", "no moving joint between '" + base_link + "' and '" + tip_link + "'");
    }
    if (expected_joints > 0 && chain.num_joints_ != expected_joints) {
      throw fail("tip_link", "the chain from '" + base_link + "' to '" + tip_link + "' has " +
                                 std::to_string(chain.num_joints_) + " moving joints, " +
                                 std::to_string(expected_joints) + " were asked for");
    }
    return chain;
  }
};

Chain Chain::FromUrdfString(std::string_view xml, const std::string& source_name,
                            const std::string& base_link, const std::string& tip_link,
                            int expected_joints) {
  return UrdfChainBuilder::Build(xml, source_name, base_link, tip_link, expected_joints);
}

Chain Chain::FromUrdfFile(const std::filesystem::path& urdf, const std::string& base_link,
                          const std::string& tip_link, int expected_joints) {
  const std::string text = ReadInputFile(urdf, kUrdfInput);
  return UrdfChainBuilder::Build(text, urdf.string(), base_link, tip_link, expected_joints);
}

}  // namespace avt::kinematics
