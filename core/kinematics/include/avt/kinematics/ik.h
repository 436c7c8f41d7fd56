// Placing the tool on a surface point: inverse kinematics for a position and an approach axis.
//
// This is the five-dimensional task of the paper's surface treatment (Section 4.1: the tool z-axis
// along n; yaw is free). It is solved by damped least squares with joint limits enforced at every
// step, the free rotation about the tool axis spent on staying near the seed. Not for the control
// loop (it iterates); used to set up scenarios and to study reach.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "avt/kinematics/chain.h"

namespace avt::kinematics {

struct ToolPlacement {
  Eigen::Vector3d position_B = Eigen::Vector3d::Zero();  // where T's origin must be, in B (m)
  Eigen::Vector3d approach_B = Eigen::Vector3d::UnitZ();  // where T's z-axis must point, unit
};

struct IkOptions {
  int max_iterations = 300;
  double position_tolerance = 1e-5;  // m
  double angle_tolerance = 1e-4;     // rad, between T's z-axis and approach_B
  double damping = 1e-2;             // DLS damping lambda (m or rad)
  double max_step = 0.2;             // largest joint change per iteration (rad or m)
  double null_space_gain = 0.05;     // pull towards the seed in the task's null space
};

struct IkResult {
  JointVector q;
  bool converged = false;
  double position_error = 0.0;  // m
  double angle_error = 0.0;     // rad
  int iterations = 0;
};

// Solves from `q_seed` (which must have chain.num_joints() finite entries, within limits).
IkResult SolveToolPlacement(const Chain& chain, const JointVector& q_seed,
                            const ToolPlacement& target, const IkOptions& options = {});

// Tries the seeds in order and returns the first converged solution, else the one with the
// smallest position error. Deterministic for the same seeds.
IkResult SolveToolPlacementFromSeeds(const Chain& chain, std::span<const JointVector> seeds,
                                     const ToolPlacement& target, const IkOptions& options = {});

// `count` seeds spread over the joint ranges by a fixed low-discrepancy sequence (continuous joints
// over [-pi, pi]), the same for the same chain.
std::vector<JointVector> SpreadSeeds(const Chain& chain, int count);

}  // namespace avt::kinematics
