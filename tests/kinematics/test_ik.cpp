// Tool placement: the solver reaches poses the robot can reach, within the joint limits.
#include <doctest/doctest.h>

#include "avt/kinematics/ik.h"
#include "kinematics_fixtures.h"

using avt::kinematics::JointVector;

TEST_CASE("tool placement finds reachable targets from a distant seed, within the limits") {
  for (const auto& chain : {avt::test::Kr6(), avt::test::SevenDof()}) {
    std::mt19937 rng(avt::test::Seed());
    const auto seeds = avt::kinematics::SpreadSeeds(chain, 8);
    int solved = 0;
    const int trials = 30;
    for (int trial = 0; trial < trials; ++trial) {
      const JointVector q_true = avt::test::RandomConfiguration(chain, rng, 0.2);
      const auto X = chain.ForwardKinematics(q_true);
      avt::kinematics::ToolPlacement target{X.translation(), X.linear().col(2)};
      const auto r = avt::kinematics::SolveToolPlacementFromSeeds(chain, seeds, target);
      CHECK(chain.WithinPositionLimits(r.q));
      if (!r.converged) continue;
      ++solved;
      const auto X_solved = chain.ForwardKinematics(r.q);
      CHECK((X_solved.translation() - target.position_B).norm() < 1e-5);
      CHECK(X_solved.linear().col(2).dot(target.approach_B) > std::cos(1e-4));
    }
    // every target is reachable by construction; a local solver from 8 seeds may still miss a
    // few near the limits, but not many
    CHECK(solved >= trials * 9 / 10);
  }
}

TEST_CASE("an unreachable target ends unconverged, within the limits") {
  const auto kr6 = avt::test::Kr6();
  avt::kinematics::ToolPlacement far{{3.0, 0.0, 0.5}, {0, 0, -1}};
  JointVector home(6);
  home << 0, -1.5708, 1.5708, 0, 1.5708, 0;
  const auto r = avt::kinematics::SolveToolPlacement(kr6, home, far);
  CHECK_FALSE(r.converged);
  CHECK(kr6.WithinPositionLimits(r.q));
  CHECK(r.position_error > 1.5);
}
