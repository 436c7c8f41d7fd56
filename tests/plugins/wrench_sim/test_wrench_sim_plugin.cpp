// org.avteleop.sim.wrench through the plugin host: the pad's force in front of a sheet, a press a
// little behind it, and nothing from the sheet when the tool is on its other side (issue 23: the
// signed distance to an open sheet read 2364 N with the tool 0.215 m behind the door).
#include <cmath>
#include <fstream>

#include <doctest/doctest.h>

#include "avt/abi/ext/wrench.h"
#include "avt/config/document.h"
#include "avt/kinematics/chain.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "test_support.h"

using namespace avt;

namespace {

const double kHome[6] = {0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0};
constexpr double kPad = 0.0033, kStiffness = 4700.0, kMass = 1.2;

std::string Urdf() { return (avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf").string(); }

// A 2 m x 2 m horizontal sheet (two triangles, counter-clockwise seen from above: its normal is +z)
std::filesystem::path WriteSheet() {
  const auto file = avt::test::ScratchDir("wrench_sim") / "sheet.obj";
  std::ofstream out(file);
  out << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n";
  return file;
}

// The contact force in B that the sensor reports with the TCP `height` above the sheet (negative:
// below it), the robot at home; noise and bias off, so it is the pad's force plus the weight.
Eigen::Vector3d ContactAt(double height) {
  const auto tcp = kinematics::Chain::FromUrdfFile(Urdf(), "base_link", "polisher_tcp");
  const auto flange = kinematics::Chain::FromUrdfFile(Urdf(), "base_link", "tool0");
  kinematics::JointVector q(6);
  for (int i = 0; i < 6; ++i) q[i] = kHome[i];
  const Eigen::Isometry3d X_BT = tcp.ForwardKinematics(q), X_BS = flange.ForwardKinematics(q);
  const double sheet_z = X_BT.translation().z() - height;

  char params[1024];
  std::snprintf(params, sizeof params,
                "urdf = \"%s\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\nsensor_link = \"tool0\"\n"
                "workpiece = \"%s\"\nworkpiece_xyz = [0.0, 0.0, %.9f]\nworkpiece_rpy = [0.0, 0.0, 0.0]\n"
                "pad_thickness = %g\nstiffness = %g\ndamping = 30.0\nfriction = 0.3\ntool_mass = %g\n"
                "noise = 0.0\nbias = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
                Urdf().c_str(), WriteSheet().c_str(), sheet_z, kPad, kStiffness, kMass);
  const auto doc = config::Document::ParseString(params, "ft.toml", avt::test::SourceDir() / "assets/cells");
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins/avt_wrench_sim.so"));
  plugin_host::HostClock clock;
  avt_joint_state_t state{};
  state.struct_size = sizeof state;
  state.joint_count = 6;
  for (int i = 0; i < 6; ++i) state.q[i] = kHome[i];
  state.flags = AVT_ROBOT_STATE_VALID;
  bool valid = true;
  std::string log;
  auto ft = plugin_host::PluginInstance::Create(
      lib, "org.avteleop.sim.wrench", "ft", doc->AsOpaqueTable(), &clock,
      [&log](avt_log_severity_t, const std::string& source, const std::string& m) { log += source + ": " + m + "\n"; },
      [&](plugin_host::InstanceHost& host) { host.SetCellState(&state, &valid); });
  INFO(log);
  const auto* wrench =
      static_cast<const avt_plugin_wrench_t*>(ft->plugin()->get_extension(ft->plugin(), AVT_EXT_WRENCH));
  REQUIRE(wrench);
  ft->Activate(0.01);
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, 0.01};
  REQUIRE(ft->Update(context));
  avt_wrench_sample_t sample{};
  sample.struct_size = sizeof sample;
  REQUIRE(wrench->read(ft->plugin(), &sample) == AVT_OK);
  // back into B, less the weight: the force of the sheet on the tool
  const Eigen::Vector3d F_S(sample.force[0], sample.force[1], sample.force[2]);
  return X_BS.linear() * F_S - kMass * Eigen::Vector3d(0, 0, -9.81);
}

}  // namespace

TEST_CASE("the simulated pad pushes the tool out of the sheet in front of it and a little behind it") {
  // 1 mm above the sheet: the pad is compressed by pad - 1 mm, the force along the normal
  const Eigen::Vector3d above = ContactAt(0.001);
  CHECK(above.z() == doctest::Approx(kStiffness * (kPad - 0.001)).epsilon(1e-6));
  CHECK(std::abs(above.x()) < 1e-6);
  CHECK(std::abs(above.y()) < 1e-6);
  // 5 mm too far: the TCP pushed through the surface still presses out of it, harder
  const Eigen::Vector3d behind = ContactAt(-0.005);
  CHECK(behind.z() == doctest::Approx(kStiffness * (kPad + 0.005)).epsilon(1e-6));
  // out of reach of the pad: nothing
  CHECK(ContactAt(0.01).norm() < 1e-6);
}

TEST_CASE("the tool on the other side of an open sheet feels nothing from it") {
  // 0.215 m below the sheet (the case of issue 23): unsigned distance, no contact — before, 2364 N
  CHECK(ContactAt(-0.215).norm() < 1e-6);
  // just past the deepest press the model takes for a penetration (kMaxPenetration = 3 cm)
  CHECK(ContactAt(-0.031).norm() < 1e-6);
}
