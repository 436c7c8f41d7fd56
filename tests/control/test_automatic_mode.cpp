// The automatic mode of Section 6: the trajectory generator, the operator/automatic mix, and an
// automatic treatment of a path on the door in closed loop.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "avt/control/automatic_mode.h"
#include "door_sim.h"

using avt::control::AutomaticMode;
using avt::control::ReferenceSample;
using avt::control::TrajectoryGenerator;

namespace {

// distance from p to the polyline
double DistanceToPath(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& path) {
  double best = 1e9;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d ab = path[i + 1] - path[i];
    const double s = std::clamp((p - path[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (path[i] + s * ab)).norm());
  }
  return best;
}

}  // namespace

TEST_CASE("trajectory generator: through every point, within speed and acceleration, resting at each") {
  TrajectoryGenerator g;
  const std::vector<Eigen::Vector3d> points = {{0.1, 0, 0}, {0.1, 0.05, 0}, {0.1, 0.0501, 0}, {0, 0, 0.02}};
  g.Plan(Eigen::Vector3d::Zero(), points, 0.02, 0.1, 0.5);
  const double dt = 1e-3;
  ReferenceSample previous = g.Sample(0.0);
  size_t next_point = 0;
  for (double t = dt; t < g.duration() + 1.0; t += dt) {
    const ReferenceSample s = g.Sample(t);
    CHECK(s.p_dot.norm() <= 0.02 + 1e-12);
    CHECK(s.p_ddot.norm() <= 0.1 + 1e-12);
    // consistent derivatives: positions integrate the velocity
    CHECK((s.p - previous.p).norm() <= 0.02 * dt + 1e-9);
    if (next_point < points.size() && (s.p - points[next_point]).norm() < 1e-12 && s.p_dot.norm() == 0.0) ++next_point;
    previous = s;
  }
  CHECK(next_point == points.size());
  CHECK(g.Sample(g.duration() + 5.0).done);
  CHECK((g.Sample(g.duration() + 5.0).p - points.back()).norm() < 1e-12);
  // a 0.1 m segment at 0.02 m/s and 0.1 m/s^2: 0.2 s up, 4.8 s cruise, 0.2 s down, 0.5 s dwell
  CHECK(g.Sample(5.2 + 0.25).p.isApprox(points[0]));
}

TEST_CASE("automatic mode: the operator has priority, the areas resume after the release") {
  AutomaticMode mode;
  const std::vector<Eigen::Vector3d> area = {{0.5, 0.0, 0.0}, {0.5, 0.1, 0.0}, {0.5, 0.2, 0.0}};
  mode.AddArea(area);
  ReferenceSample r;
  Eigen::Vector3d tool(0.4, 0.0, 0.2);
  double t = 0.0;
  // not engaged: a transfer starts from the tool, upwards first
  REQUIRE(mode.Reference(t, false, tool, tool, &r));
  CHECK(mode.automatic());
  CHECK((r.p - tool).norm() < 1e-9);
  // run until the tool (following the reference perfectly) is half way along the area
  while ((r.p - area[1]).norm() > 1e-9 && t < 60) {
    t += 0.01;
    REQUIRE(mode.Reference(t, false, tool, tool, &r));
    tool = r.p;
  }
  REQUIRE(t < 60);
  // the operator engages: their reference goes through, unchanged
  const Eigen::Vector3d operator_ref(0.3, -0.1, 0.25);
  REQUIRE(mode.Reference(t + 0.01, true, operator_ref, tool, &r));
  CHECK(r.p == operator_ref);
  CHECK_FALSE(mode.automatic());
  tool = operator_ref;
  // released: a new transfer from where the operator left the tool, then the rest of the area
  t += 1.0;
  REQUIRE(mode.Reference(t, false, tool, tool, &r));
  CHECK((r.p - operator_ref).norm() < 1e-9);
  bool reached_end = false;
  while (t < 200 && !r.done) {
    t += 0.01;
    REQUIRE(mode.Reference(t, false, tool, tool, &r));
    tool = r.p;
    if ((r.p - area[2]).norm() < 1e-9) reached_end = true;
  }
  CHECK(reached_end);
  CHECK(mode.areas_done() == 1);
  // done: the reference stays clearance above the last point
  REQUIRE(mode.Reference(t + 100, false, tool, tool, &r));
  CHECK(r.done);
  CHECK((r.p - (area.back() + 0.05 * Eigen::Vector3d::UnitZ())).norm() < 1e-9);
  // an empty mode has nothing to do: the controller holds
  AutomaticMode empty;
  CHECK_FALSE(empty.Reference(0.0, false, tool, tool, &r));
}

TEST_CASE("automatic treatment of a path on the door, in closed loop") {
  using avt::test::DoorSim;
  const auto chain = avt::test::Kr6Chain();
  DoorSim sim(chain, avt::control::ControllerParams{});
  sim.StartAbove(0.0, -0.05, 0.10);
  // a path on the surface, 1 mm inside it (Level 2 keeps the tool eps_d above): 20 cm along u
  std::vector<Eigen::Vector3d> path, on_surface;
  for (int i = 0; i <= 10; ++i) {
    const double u = -0.10 + 0.02 * i, v = -0.05;
    on_surface.push_back(sim.vision.SurfacePoint(u, v));
    path.push_back(on_surface.back() - 0.001 * sim.vision.Normal(u, v));
  }
  avt::control::TrajectoryLimits limits;
  limits.dwell = 0.0;
  AutomaticMode mode(limits, sim.vision.Normal(0.0, -0.05));
  mode.AddArea(path);
  ReferenceSample r;
  double max_deviation = 0.0, min_d = 1e9;
  bool on_path = false;
  sim.Run(60.0, [&](double t) {
    const Eigen::Vector3d tool = sim.tool();
    if (!mode.Reference(t, false, tool, tool, &r)) return r.p;
    return r.p;
  });
  for (const auto& s : sim.samples) {
    min_d = std::min(min_d, s.d);
    // along the path (after the tool has come down onto it), measure the deviation from it
    const double to_path = DistanceToPath(s.tool, on_surface);
    if (to_path < 0.003) on_path = true;
    const bool retreating = (s.p_ref - path.back()).norm() > 1e-9 && (s.p_ref - path.back()).dot(sim.vision.Normal(0.0, -0.05)) > 1e-6 &&
                            DistanceToPath(s.p_ref, path) > 1e-6;
    if (on_path && !retreating) max_deviation = std::max(max_deviation, to_path);
  }
  MESSAGE("automatic path: min d " << min_d * 1e3 << " mm, max distance from the surface path "
                                   << max_deviation * 1e3 << " mm, areas done " << mode.areas_done());
  CHECK(mode.areas_done() == 1);
  CHECK(min_d > 0.002 - 0.00005);
  // the tool rides eps_d = 2 mm above the path: distance from the path ~2 mm, never far off
  CHECK(max_deviation < 0.002 + 0.0015);
}

TEST_CASE("an area waits for the tool to arrive at its first point") {
  avt::control::TrajectoryLimits limits;
  limits.dwell = 0.0;
  AutomaticMode mode(limits);
  const std::vector<Eigen::Vector3d> area = {{0.5, 0.0, 0.0}, {0.5, 0.1, 0.0}};
  mode.AddArea(area);
  ReferenceSample r;
  Eigen::Vector3d tool(0.5, 0.0, 0.1);
  double t = 0.0;
  // the tool follows the transfer down to 2 cm above the first point, then stays there (as if
  // Level 2 were still slowing it): the reference waits at the first point
  for (; t < 20.0; t += 0.01) {
    REQUIRE(mode.Reference(t, false, tool, tool, &r));
    tool = r.p.z() > 0.02 ? r.p : Eigen::Vector3d(0.5, 0.0, 0.02);
  }
  CHECK((r.p - area[0]).norm() < 1e-6);
  // the tool arrives: the area runs
  tool = area[0];
  for (; t < 40.0 && !r.done; t += 0.01) {
    REQUIRE(mode.Reference(t, false, tool, tool, &r));
    tool = r.p;
  }
  CHECK(mode.areas_done() == 1);
}
