// Workpiece registration from the views of three simulated Kinect v1 (Kinect noise, an arm and
// clutter in view), the door misplaced by up to 3 cm and 5 deg, and by 8-10 cm and 14-15 deg (the
// wide basin, about the vertical): time and error, ours and PCL's ICP
// and point-to-plane ICP and Open3D's point-to-plane ICP side by side on the same surface points
// (ours after its crop, pixel stride and voxel grid, so that the comparison is about the
// registration itself; the peers' target is the model's surface sampled every 2 mm; they get no
// silhouette: a cloud does not carry the pixel grid).
#include <chrono>
#include <cstdio>

#include "../../tests/vision/vision_scene.h"
#include "avt/vision/registration.h"
#include "bench.h"
#include "../open3d/open3d_peers.h"
#include "../pcl/pcl_peers.h"

namespace avt::bench {

int BenchRegistration(bool with_peers) {
  test::VisionScene s;
  std::printf("registration: the door in the fused cloud of three Kinect v1 (noise, an arm, clutter), %u threads\n",
              std::thread::hardware_concurrency());
  std::printf("GL for the depth images: %s\n", s.context.renderer().c_str());
  const Eigen::Isometry3d nominal = test::DoorNominal();
  const double deg = M_PI / 180.0;
  struct Case {
    Eigen::Vector3d offset, rpy;
  };
  const Case cases[] = {{{0.02, -0.01, 0.015}, {0.0, 0.0, 3.0 * deg}},
                        {{-0.03, 0.02, -0.01}, {2.0 * deg, 0.0, -5.0 * deg}},
                        {{0.01, 0.03, 0.02}, {0.0, 3.0 * deg, 4.0 * deg}},
                        {{0.0, 0.0, 0.02}, {3.0 * deg, 0.0, 0.0}},
                        // the wide basin: up to 10 cm and 15 deg, no coarse alignment
                        {{0.07, -0.07, 0.0}, {0.0, 0.0, 15.0 * deg}},
                        {{-0.06, 0.05, 0.06}, {10.0 * deg, 0.0, -11.0 * deg}},
                        {{-0.1, 0.0, 0.03}, {0.0, 3.0 * deg, -15.0 * deg}},
                        {{0.0, 0.08, 0.02}, {-3.0 * deg, 2.0 * deg, 14.0 * deg}}};
  const auto t_setup = std::chrono::steady_clock::now();
  vision::WorkpieceRegistration registration(s.door);
  std::printf("the model's hierarchy and boundary (%zu segments), once per workpiece: %.1f ms\n", registration.boundary_segments(),
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_setup).count());
  uint32_t seed = 11;
  for (const Case& c : cases) {
    const Eigen::Isometry3d actual = test::Misplace(nominal, c.offset, c.rpy);
    const auto views = s.Views(actual, true, seed++);
    size_t pixels = 0;
    for (const auto& v : views)
      for (int i = 0; i < v.k.width * v.k.height; ++i) pixels += v.depth[i] > 0.0f;
    double best = 1e9, prepare = 1e9;
    vision::RegistrationResult r;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      r = registration.Register(views, getenv("AVT_DBG") ? actual : nominal);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (ms < best) {
        best = ms;
        prepare = r.prepare_s * 1e3;
      }
    }
    double before_m, before_rad, after_m, after_rad;
    test::PoseError(s.door, nominal, actual, &before_m, &before_rad);
    test::PoseError(s.door, r.X_BW, actual, &after_m, &after_rad);
    std::printf("misplaced %5.1f mm / %4.2f deg (%zu valid pixels): ours %6.1f ms, error %.3f mm / %.4f deg at the worst "
                "vertex, %zu points used, %.0f %% inliers, %zu of %zu silhouette pairs on the edge, %d iterations "
                "(back-projection, crop, voxels %.0f ms of it)\n",
                before_m * 1e3, before_rad / deg, pixels, best, after_m * 1e3, after_rad / deg, r.points_used,
                r.inlier_fraction * 100.0, r.silhouette_inliers, r.silhouette_pairs, r.iterations, prepare);
    {  // the error in the door's own frame (x along its length, y its height, z its normal)
      const Eigen::Isometry3d d = actual.inverse() * r.X_BW;
      const Eigen::AngleAxisd aa(d.linear());
      const Eigen::Vector3d w = aa.axis() * aa.angle() / deg;
      std::printf("    in the door's frame: translation %+.3f %+.3f %+.3f mm, rotation %+.4f %+.4f %+.4f deg\n",
                  d.translation().x() * 1e3, d.translation().y() * 1e3, d.translation().z() * 1e3, w.x(), w.y(), w.z());
    }
    if (!with_peers || (!HavePcl() && !HaveOpen3d())) continue;
    const std::vector<Eigen::Vector3d> prepared = registration.PointsInB();
    std::vector<PeerResult> peers = PclPeers(prepared, s.door, nominal, 0.002);
    for (auto& peer : Open3dPeers(prepared, s.door, nominal, 0.002)) peers.push_back(peer);
    for (const PeerResult& peer : peers) {
      double m, rad;
      test::PoseError(s.door, peer.X_BW, actual, &m, &rad);
      std::printf("    %-26s %8.1f ms, error %7.3f mm / %.4f deg%s (%zu scene points, %zu model points)\n",
                  peer.name.c_str(), peer.ms, m * 1e3, rad / deg, peer.converged ? "" : ", not converged",
                  peer.source_points, peer.target_points);
    }
  }
  if (!HavePcl()) std::printf("(PCL not found at configure time: the PCL peers are not built)\n");
  if (!HaveOpen3d()) std::printf("(Open3D not found at configure time: the Open3D peers are not built)\n");
  return 0;
}

}  // namespace avt::bench
