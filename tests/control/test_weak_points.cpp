#include <doctest/doctest.h>
#include <cstdio>
#include "door_sim.h"
TEST_CASE("trace") {
  for (auto mode : {avt::control::Mode::kPaperExact, avt::control::Mode::kRobust}) {
  avt::control::ControllerParams params;
  params.mode = mode;
  auto chain = avt::kinematics::Chain::FromUrdfFile(avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf","base_link", "polisher_tcp", 6);
  avt::test::DoorSim sim(chain, params);
  sim.StartAbove(0.1, -0.1, 0.03);
  const Eigen::Vector3d start = sim.tool();
  const Eigen::Vector3d n = sim.vision.Normal(0.1, -0.1);
  sim.Run(20, [&](double t) { return Eigen::Vector3d(start - n * 0.1 * std::min(t, 0.5)); });
  const auto& s = sim.samples.back();
  Eigen::Vector3d e = s.p_ref - s.tool;
  Eigen::Vector3d nn; double d; sim.vision.Measure(s.tool, &d, &nn);
  std::printf("e_p along n %.3f mm, lateral %.3f mm; n_meas vs n_start angle %.3f deg; e_o %.4f %.4f deg\n", e.dot(n)*1e3, (e - e.dot(n)*n).norm()*1e3, std::acos(std::min(1.0, -nn.dot(n)))*57.3, s.e_o.x()*57.3, s.e_o.y()*57.3);
  Eigen::Vector3d z = chain.ForwardKinematics(s.q).linear().col(2);
  std::printf("tool z vs n_meas angle %.4f deg\n", std::acos(std::min(1.0, z.dot(nn)))*57.3);
  }
}
