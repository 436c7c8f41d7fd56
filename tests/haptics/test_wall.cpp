// The virtual wall under the operator's hand: 60 s of contact with the door at 1 kHz, the stylus
// at the device's maximum stiffness, with and without 50 ms of link delay each way on the
// coupling of Eq. (10) to the remote tool.
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>

#include <doctest/doctest.h>

#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/haptic_renderer.h"
#include "avt/haptics/simulated_stylus.h"

using namespace avt;

namespace {

struct WallRun {
  double max_penetration = 0.0;  // m, after the first 2 s
  double energy_early = 0.0;     // J, the most between 10 and 20 s
  double energy_late = 0.0;      // J, the most between 50 and 60 s
  double max_speed = 0.0;        // m/s of the stylus after 2 s
  double rms_normal_speed = 0.0; // m/s along the normal over 5..60 s (the buzz)
  double min_observer = 0.0;     // J, the passivity observer's lowest
  double dissipated = 0.0;       // J, by the passivity controller
  double max_force = 0.0;        // N, largest rendered component
};

// delay_s: one-way link delay of both the stylus going out and the tool coming back
struct WallSetup {
  double delay_s = 0.0;   // one-way link delay, both ways
  bool coupling = true;   // engaged: Eq. (10) to the remote tool on top of the wall
  bool passivity = true;
  bool slide = false;     // the hand slides +-15 mm along the surface at 0.25 Hz while pressing
  double hand_damping = 2.0;
  double stylus_filter_hz = 5.0;
  double inertia = 0.02;  // A_h, N s^2/m
};

WallRun RunWall(const WallSetup& setup) {
  const double delay_s = setup.delay_s;
  const bool coupling = setup.coupling, passivity = setup.passivity, slide = setup.slide;
  const geometry::DoorPanel door;
  const geometry::MeshDistance surface(door.MakeMesh());
  const double u0 = 0.1, v0 = -0.1;
  const Eigen::Vector3d c(u0, v0, door.Height(u0, v0));
  const Eigen::Vector3d n = door.Normal(u0, v0);
  const Eigen::Vector3d tangent = n.cross(Eigen::Vector3d::UnitY()).normalized();

  haptics::HapticRendererParams params;  // the Touch: 1 N, and 1000 N/m (its weakest axis 1.02 N/mm)
  params.passivity = passivity;
  params.stylus_filter_hz = setup.stylus_filter_hz;
  params.gains.A = Eigen::Vector3d::Constant(setup.inertia);
  haptics::WorkspaceMapping mapping(Eigen::Matrix3d::Identity(), 1.0);
  mapping.Anchor(Eigen::Vector3d::Zero(), c + 0.02 * n);
  haptics::HapticRenderer renderer(params, mapping, &surface);
  haptics::StylusModel model;
  model.hand_damping = setup.hand_damping;
  haptics::SimulatedStylus stylus(model);
  stylus.Reset(Eigen::Vector3d::Zero());
  renderer.Reset(Eigen::Vector3d::Zero());

  // the remote side: the robot tool follows the stylus (late), stopped 2 mm off the surface by the
  // controller's approach constraint; its state comes back late too
  const double T = 0.001, Tc = 0.01, omega = 20.0;
  const int delay_ticks = static_cast<int>(std::lround(delay_s / T));
  std::deque<Eigen::Vector3d> outgoing;        // stylus positions on their way to the robot
  std::deque<haptics::ToolSample> incoming;    // tool samples on their way back
  Eigen::Vector3d tool_p = mapping.ToRobot(Eigen::Vector3d::Zero()), tool_v = Eigen::Vector3d::Zero(),
                  tool_a = Eigen::Vector3d::Zero();
  haptics::ToolSample latest;

  WallRun r;
  r.min_observer = 0.0;
  double sum_vn2 = 0.0;
  int n_vn = 0;
  const Eigen::Vector3d press = -(0.02 + 0.003) * n;  // the hand means to go 3 mm behind the surface
  for (int k = 0; k < 61000; ++k) {
    const double t = k * T;
    Eigen::Vector3d hand, hand_v = Eigen::Vector3d::Zero();
    if (t < 1.0) {
      const double s = t, S = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
      hand = S * press;
    } else {
      hand = press;
      if (slide) {
        const double w = 2.0 * std::numbers::pi * 0.25;
        hand += 0.015 * std::sin(w * (t - 1.0)) * tangent;
        hand_v = 0.015 * w * std::cos(w * (t - 1.0)) * tangent;
      }
    }
    // the haptic loop: read the stylus, compute, write the force
    const auto& out = renderer.Tick(stylus.position(), stylus.velocity(), latest, coupling, t, T);
    stylus.SetForce(out.force);
    stylus.Step(hand, hand_v, T);

    // the link and the robot at 100 Hz
    outgoing.push_back(out.stylus_B);
    if (static_cast<int>(outgoing.size()) > delay_ticks + 1) outgoing.pop_front();
    if (k % 10 == 0) {
      const Eigen::Vector3d target = outgoing.front();
      const Eigen::Vector3d v_before = tool_v;
      tool_a = omega * omega * (target - tool_p) - 2.0 * omega * tool_v;
      tool_v += Tc * tool_a;
      if (tool_v.norm() > 0.25) tool_v *= 0.25 / tool_v.norm();
      tool_p += Tc * tool_v;
      const geometry::ClosestPoint cp = surface.Query(tool_p);
      const double d = cp.side * cp.distance;
      if (d < 0.002) {  // Level 2 keeps the tool 2 mm off
        tool_p += (0.002 - d) * cp.normal;
        const double vn = tool_v.dot(cp.normal);
        if (vn < 0) tool_v -= vn * cp.normal;
      }
      tool_a = (tool_v - v_before) / Tc;  // what the robot's measured joint rates would show
      haptics::ToolSample sample{tool_p, tool_v, tool_a, t, true};
      incoming.push_back(sample);
    }
    while (!incoming.empty() && incoming.front().stamp_s + delay_s <= t + 1e-9) {
      latest = incoming.front();
      incoming.pop_front();
    }

    if (t > 2.0) {
      r.max_penetration = std::max(r.max_penetration, out.penetration);
      r.max_speed = std::max(r.max_speed, stylus.velocity().norm());
    }
    if (t > 5.0) {
      const double vn = stylus.velocity().dot(n);
      sum_vn2 += vn * vn;
      ++n_vn;
    }
    const double energy = stylus.Energy(hand) + 0.5 * params.wall_stiffness * out.penetration * out.penetration;
    if (t >= 10.0 && t < 20.0) r.energy_early = std::max(r.energy_early, energy);
    if (t >= 50.0) r.energy_late = std::max(r.energy_late, energy);
    r.min_observer = std::min(r.min_observer, renderer.passivity().energy());
    r.max_force = std::max(r.max_force, out.force.cwiseAbs().maxCoeff());
  }
  r.rms_normal_speed = std::sqrt(sum_vn2 / n_vn);
  r.dissipated = renderer.passivity().dissipated();
  return r;
}

void Report(const char* name, const WallRun& r) {
  MESSAGE(name << ": penetration max " << r.max_penetration * 1e3 << " mm, energy 10-20 s " << r.energy_early * 1e3
               << " mJ, 50-60 s " << r.energy_late * 1e3 << " mJ, normal speed rms " << r.rms_normal_speed * 1e3
               << " mm/s, max speed " << r.max_speed << " m/s, observer min " << r.min_observer * 1e3
               << " mJ, dissipated " << r.dissipated * 1e3 << " mJ, max force " << r.max_force << " N");
}

// The stated bounds (docs/SAFETY.md): the stylus never sinks more than the device's force limit over
// its stiffness, 1 N / 1000 N/m = 1 mm; the energy stored in the contact does not grow; the wall
// does not buzz (normal velocity rms under 1 mm/s while held still).
void CheckHolds(const WallRun& r, bool slide) {
  CHECK(r.max_penetration < 0.001);
  CHECK(r.energy_late <= 1.05 * r.energy_early + 1e-6);
  CHECK(r.max_speed < 0.1);
  CHECK(r.max_force <= 1.0 + 1e-12);
  if (!slide) CHECK(r.rms_normal_speed < 0.001);
}

}  // namespace

TEST_CASE("the wall alone (not engaged) holds for 60 s at 1 kHz, held still and sliding") {
  for (const bool slide : {false, true}) {
    WallSetup setup;
    setup.coupling = false;
    setup.slide = slide;
    const WallRun r = RunWall(setup);
    Report(slide ? "wall alone, sliding" : "wall alone, still", r);
    CheckHolds(r, slide);
    CHECK(r.max_penetration > 0.0005);  // it is the wall that holds the hand's 0.9 N here
    CHECK(r.min_observer > -1e-4);
  }
}

TEST_CASE("engaged, the wall and Eq. (10) hold for 60 s at 1 kHz, with and without 50 ms of link delay each way") {
  for (const double delay : {0.0, 0.05}) {
    for (const bool slide : {false, true}) {
      WallSetup setup;
      setup.delay_s = delay;
      setup.slide = slide;
      const WallRun r = RunWall(setup);
      MESSAGE("delay " << delay * 1e3 << " ms");
      Report(slide ? "engaged, sliding" : "engaged, still", r);
      CheckHolds(r, slide);
      CHECK(r.min_observer > -1e-4);
    }
  }
}

TEST_CASE("measured: the stylus acceleration filter of the A_h term, and the passivity controller with a loose grip") {
  // A_h = 2 N s^2/m (the paper's 0.02 read per cm) renders 2 kg of inertia on a 45 g stylus; with
  // its acceleration estimate filtered at 30 Hz the rendering chatters at the device limit (the wall
  // then buzzes); at 5 Hz it does not, here (in the closed loop with the robot it still does:
  // tests/app/test_scenarios.cpp)
  WallSetup fast;
  fast.inertia = 2.0;
  fast.stylus_filter_hz = 30.0;
  const WallRun chatter = RunWall(fast);
  Report("A_h 2 N s^2/m, acceleration filtered at 30 Hz", chatter);
  CHECK(chatter.rms_normal_speed > 0.001);
  fast.stylus_filter_hz = 5.0;
  const WallRun calm = RunWall(fast);
  Report("A_h 2 N s^2/m, acceleration filtered at 5 Hz", calm);
  CheckHolds(calm, false);
  // a loose grip (0.2 N s/m) under 50 ms of delay, sliding: with and without the passivity controller
  WallSetup loose;
  loose.delay_s = 0.05;
  loose.slide = true;
  loose.hand_damping = 0.2;
  const WallRun with = RunWall(loose);
  loose.passivity = false;
  const WallRun without = RunWall(loose);
  Report("loose grip, 50 ms, passivity on", with);
  Report("loose grip, 50 ms, passivity off", without);
  CheckHolds(with, true);
}

#include "avt/alloc_counter.h"

TEST_CASE("a haptic period (mapping, Eq. (10), proxy, passivity) allocates nothing") {
  const geometry::DoorPanel door;
  const geometry::MeshDistance surface(door.MakeMesh());
  haptics::WorkspaceMapping mapping(Eigen::Matrix3d::Identity(), 4.0);
  mapping.Anchor(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.05));
  haptics::HapticRenderer renderer({}, mapping, &surface);
  renderer.Reset(Eigen::Vector3d::Zero());
  haptics::ToolSample tool{Eigen::Vector3d(0.0, 0.0, 0.04), Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), 0.0, true};
  double t = 0.0;
  avt::test::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) {
    t += 0.001;
    const Eigen::Vector3d p(0.01 * std::sin(t), 0.0, -0.02 * t);  // down into the door and along it
    renderer.Tick(p, Eigen::Vector3d(0.01, 0, -0.02), tool, true, t, 0.001);
  }
  CHECK(counter.count() == 0);
  CHECK(renderer.output().contact);
}
