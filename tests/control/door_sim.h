// A closed loop for controller tests: the KR6 of the assets tracking q_c perfectly (the measured
// state of the next period is the command of this one), the door of the default cell as the
// vision system sees it ({d, n} from the exact closest point of the analytic surface), and a
// reference the test drives.
#pragma once

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "avt/control/task_priority_controller.h"
#include "avt/geometry/door_panel.h"
#include "avt/kinematics/ik.h"
#include "avt/kinematics/rpy.h"
#include "test_support.h"

namespace avt::test {

// The KR6 R900 sixx of the assets, base to the polisher's TCP.
inline kinematics::Chain Kr6Chain() {
  return kinematics::Chain::FromUrdfFile(SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link",
                                         "polisher_tcp", 6);
}

struct DoorVision {
  geometry::DoorPanel door;
  Eigen::Isometry3d X_BD = Eigen::Isometry3d::Identity();  // door frame in B (the default cell)

  DoorVision() {
    X_BD.linear() = kinematics::RotationFromRpy({0, 0, M_PI / 2});
    X_BD.translation() = Eigen::Vector3d(0.50, 0.0, -0.03);
  }

  // The point of the surface nearest to p_B (door frame search: coarse grid, then finer ones).
  Eigen::Vector3d ClosestPoint(const Eigen::Vector3d& p_B) const {
    const Eigen::Vector3d p = X_BD.inverse() * p_B;
    auto dist2 = [&](double u, double v) {
      const double dz = door.Height(u, v) - p.z();
      return (u - p.x()) * (u - p.x()) + (v - p.y()) * (v - p.y()) + dz * dz;
    };
    double bu = p.x(), bv = p.y(), best = dist2(bu, bv);
    for (double span : {0.04, 0.002, 0.0001}) {
      const double cu = bu, cv = bv, step = span / 20.0;
      for (int i = -20; i <= 20; ++i) {
        for (int j = -20; j <= 20; ++j) {
          const double u = cu + i * step, v = cv + j * step;
          const double f = dist2(u, v);
          if (f < best) {
            best = f;
            bu = u;
            bv = v;
          }
        }
      }
    }
    // Gauss-Newton to machine precision: a quantised closest point would be vision noise that
    // the finite differences of Table 1 amplify by 1/Ts^2
    for (int it = 0; it < 8; ++it) {
      const Eigen::Vector2d g = door.Gradient(bu, bv);
      const Eigen::Vector3d r(bu - p.x(), bv - p.y(), door.Height(bu, bv) - p.z());
      Eigen::Matrix<double, 3, 2> J;
      J << 1, 0, 0, 1, g.x(), g.y();
      const Eigen::Vector2d step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
      bu += step.x();
      bv += step.y();
      if (step.norm() < 1e-15) break;
    }
    return X_BD * Eigen::Vector3d(bu, bv, door.Height(bu, bv));
  }

  // {d, n}: distance to the nearest point and the unit vector from the tool towards it.
  void Measure(const Eigen::Vector3d& tool_B, double* d, Eigen::Vector3d* n) const {
    const Eigen::Vector3d c = ClosestPoint(tool_B);
    *d = (c - tool_B).norm();
    *n = *d > 1e-12 ? Eigen::Vector3d((c - tool_B) / *d) : Eigen::Vector3d(-SurfaceNormal(tool_B));
  }

  // Outward normal of the surface below a point, in B.
  Eigen::Vector3d SurfaceNormal(const Eigen::Vector3d& p_B) const {
    const Eigen::Vector3d c = X_BD.inverse() * ClosestPoint(p_B);
    return X_BD.linear() * door.Normal(c.x(), c.y());
  }

  // The surface point at door coordinates (u, v), in B.
  Eigen::Vector3d SurfacePoint(double u, double v) const {
    return X_BD * Eigen::Vector3d(u, v, door.Height(u, v));
  }
  Eigen::Vector3d Normal(double u, double v) const { return X_BD.linear() * door.Normal(u, v); }
};

struct SimSample {
  double t;
  kinematics::JointVector q, q_dot, q_ddot;
  Eigen::Vector3d tool, p_ref;
  kinematics::Vector6 p;
  double d, phi_d;
  bool approach_active, holding;
  Eigen::Vector2d e_o;
};

class DoorSim {
 public:
  DoorSim(const kinematics::Chain& chain, const control::ControllerParams& params)
      : chain_(chain), controller_(chain, params) {}

  // Puts the tool `height` above door point (u, v), perpendicular to it, tilted by `tilt` rad
  // about the door's x axis.
  void StartAbove(double u, double v, double height, double tilt = 0.0) {
    kinematics::JointVector home(6);
    home << 0, -M_PI / 2, M_PI / 2, 0, M_PI / 2, 0;
    const Eigen::Vector3d n = vision.Normal(u, v);
    Eigen::Vector3d approach = -n;
    if (tilt != 0.0) approach = Eigen::AngleAxisd(tilt, vision.X_BD.linear().col(0)) * approach;
    kinematics::ToolPlacement target{vision.SurfacePoint(u, v) + height * n, approach};
    auto r = kinematics::SolveToolPlacementFromSeeds(chain_, std::vector<kinematics::JointVector>{home}, target);
    REQUIRE(r.converged);
    q_ = r.q;
    q_dot_ = kinematics::JointVector::Zero(6);
    controller_.Reset(q_, q_dot_);
    history_.clear();
  }

  // Runs for `duration` s with the reference given by `reference(t)`.
  void Run(double duration, const std::function<Eigen::Vector3d(double)>& reference) {
    const double Ts = controller_.params().Ts;
    const int steps = static_cast<int>(std::lround(duration / Ts));
    for (int k = 0; k < steps; ++k) {
      control::ControllerInput in;
      in.time_s = t_;
      // the state the robot reports: now, or `delay_periods` periods old (a robot behind a network
      // and an interpolator, e.g. KUKA RSI at 12 ms: ~3 periods from command to measured motion)
      history_.push_back({q_, q_dot_});
      if (history_.size() > static_cast<size_t>(delay_periods) + 1) history_.erase(history_.begin());
      in.q = history_.front().first;
      in.q_dot = history_.front().second;
      in.robot_stamp_s = t_;
      // the host computes {d, n} from the reported state
      const Eigen::Vector3d tool = chain_.ForwardKinematics(in.q).translation();
      vision.Measure(tool, &in.d, &in.n);
      in.vision_valid = true;
      in.vision_stamp_s = t_;
      in.p_ref = reference(t_);
      in.reference_valid = true;
      in.reference_stamp_s = t_;
      if (corrupt) corrupt(t_, &in);
      control::ControllerOutput out;
      controller_.Step(in, &out);
      samples.push_back({t_, q_, q_dot_, out.q_ddot_c, tool, in.p_ref, out.p, in.d, out.terms.phi_d,
                         out.terms.approach_active, out.holding, out.terms.e_o});
      last = out;
      q_ = out.q_c;  // perfect inner loop: the robot is where it was commanded
      q_dot_ = out.q_dot_c;
      t_ += Ts;
    }
  }

  const kinematics::Chain& chain() const { return chain_; }
  control::TaskPriorityController& controller() { return controller_; }
  Eigen::Vector3d tool() const { return chain_.ForwardKinematics(q_).translation(); }
  const kinematics::JointVector& q() const { return q_; }

  DoorVision vision;
  std::vector<SimSample> samples;
  control::ControllerOutput last;
  std::function<void(double, control::ControllerInput*)> corrupt;
  int delay_periods = 0;  // how old the measured state is, in control periods

 private:
  kinematics::Chain chain_;
  control::TaskPriorityController controller_;
  kinematics::JointVector q_, q_dot_;
  std::vector<std::pair<kinematics::JointVector, kinematics::JointVector>> history_;
  double t_ = 0.0;
};

}  // namespace avt::test
