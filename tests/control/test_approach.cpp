// The stack in closed loop on the door: the approach constraint, orientation convergence, limits
// and holds.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "door_sim.h"

using avt::control::ControllerParams;
using avt::control::Mode;
using avt::test::DoorSim;

namespace {

avt::kinematics::Chain Kr6() {
  return avt::kinematics::Chain::FromUrdfFile(avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf",
                                              "base_link", "polisher_tcp", 6);
}

struct PushResult {
  double min_d, final_d, band, final_lateral;
};

// The operator pushes the reference 2 cm into the surface at 0.1 m/s, starting 3 cm above it.
PushResult Push(Mode mode, double u = 0.10, double v = -0.10) {
  ControllerParams params;
  params.mode = mode;
  DoorSim sim(Kr6(), params);
  sim.StartAbove(u, v, 0.03);
  const Eigen::Vector3d start = sim.tool();
  const Eigen::Vector3d n = sim.vision.Normal(u, v);
  sim.Run(20.0, [&](double t) { return Eigen::Vector3d(start - n * 0.1 * std::min(t, 0.5)); });
  PushResult r{1e9, 0, 0, 0};
  double lo = 1e9, hi = -1e9;
  for (const auto& s : sim.samples) {
    r.min_d = std::min(r.min_d, s.d);
    if (s.t > 15.0) {
      lo = std::min(lo, s.d);
      hi = std::max(hi, s.d);
    }
  }
  r.final_d = sim.samples.back().d;
  r.band = hi - lo;
  const Eigen::Vector3d offset = sim.tool() - sim.vision.SurfacePoint(u, v);
  r.final_lateral = (offset - offset.dot(n) * n).norm();
  MESSAGE("mode " << (mode == Mode::kRobust ? std::string("robust") : std::string("paper")) << ": min d " << r.min_d * 1e3
                  << " mm, final d " << r.final_d * 1e3 << " mm, band " << r.band * 1e3 << " mm, lateral "
                  << r.final_lateral * 1e3 << " mm");
  return r;
}

}  // namespace

TEST_CASE("pushing the reference 2 cm into the door: the tool stops eps_d above it") {
  // robust: the one-period-ahead reaching law of fix (g) never lets d below eps_d; the sliding
  // band (how far below eps_d d may go) is 0 by construction, 0.05 mm allowed for round-off
  const auto robust = Push(Mode::kRobust);
  CHECK(robust.min_d > 0.002 - 0.00005);
  CHECK(robust.final_d == doctest::Approx(0.002).epsilon(0.02));  // rests at eps_d (+-0.04 mm)
  CHECK(robust.band < 0.0005);
  CHECK(robust.final_lateral < 0.0001);
  // Table 1 literally: d stays above eps_d too, but the switching of u2 = 0.45 m/s^2 every
  // Ts = 10 ms chatters phi_d by up to u2 Ts = 4.5 mm, and the tool rests ~1.8 mm higher
  const auto paper = Push(Mode::kPaperExact);
  CHECK(paper.min_d > 0.002 - 0.0005);
  CHECK(paper.band < 0.0005);
  CHECK(paper.final_d > 0.003);
}
